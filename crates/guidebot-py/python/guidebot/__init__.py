"""guidebot: behavior-based, map-less navigation for small differential-drive indoor robots.

The navigation core the firmware runs, the simulator and its scenarios, and the CLI's logs,
from Python::

    import guidebot

    outcome = guidebot.Simulation(guidebot.Scenario.builtin("table2-test5")).run()
    outcome.metrics.reached, outcome.trace.x          # on the true position; a float64 array

    trace = guidebot.read_mcap("run.mcap")             # a log from `guidebot run ... --out`

    rows = guidebot.run_suite(["doorway:20", "barn:0-9"])   # a dict per run, judged on the truth
    worlds = guidebot.generate("u-trap", count=5, seed=7)     # five Scenarios
    motor = guidebot.sysid(setpoints, speeds, ts=0.01, poles=2, zeros=1)  # fits %, a, b, ...

    nav = guidebot.Navigator(route=[(4.04, 6.55), (3.54, 9.56)])
    command = nav.step(guidebot.SensorFrame(ranges=..., compass=..., encoders=...), 0.01)

Optional parts: `guidebot.plot` (`pip install guidebot[plot]`, matplotlib) draws the paper's
figures; `guidebot.gym` (`pip install guidebot[gym]`) is a gymnasium environment.
"""

from guidebot._guidebot import (
    BEHAVIORS,
    EVENTS,
    MAX_RANGE_SENSORS,
    MAX_WAYPOINTS,
    Command,
    Config,
    ConfigError,
    InternalError,
    Metrics,
    Navigator,
    PidOutput,
    Pose,
    Problem,
    Scenario,
    ScenarioError,
    SensorFrame,
    Simulation,
    WheelSpeeds,
    __version__,
    generate,
    run_many,
    run_suite,
    sysid,
)
from guidebot._mcap import read_mcap
from guidebot._trace import COLUMNS, Outcome, Trace

__all__ = [
    "BEHAVIORS",
    "COLUMNS",
    "Command",
    "Config",
    "ConfigError",
    "EVENTS",
    "InternalError",
    "MAX_RANGE_SENSORS",
    "MAX_WAYPOINTS",
    "Metrics",
    "Navigator",
    "Outcome",
    "PidOutput",
    "Pose",
    "Problem",
    "Scenario",
    "ScenarioError",
    "SensorFrame",
    "Simulation",
    "Trace",
    "WheelSpeeds",
    "__version__",
    "generate",
    "read_mcap",
    "run_many",
    "run_suite",
    "sysid",
]
