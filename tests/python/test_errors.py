"""No Rust panic reaches Python: every binding runs inside a guard that turns one into
`guidebot.InternalError`, an ordinary exception."""

from __future__ import annotations

import pytest

import guidebot
import guidebot._guidebot as native


def test_a_panic_arrives_as_internal_error() -> None:
    with pytest.raises(guidebot.InternalError, match="internal error in _panic_for_tests: boom 42") as info:
        native._panic_for_tests("boom 42")
    assert isinstance(info.value, RuntimeError) and isinstance(info.value, Exception)


def test_the_exception_hierarchy() -> None:
    assert issubclass(guidebot.ScenarioError, ValueError)
    assert issubclass(guidebot.ConfigError, ValueError)
    assert issubclass(guidebot.InternalError, RuntimeError)
    for cls in (guidebot.ScenarioError, guidebot.ConfigError, guidebot.InternalError):
        assert cls.__module__ == "guidebot"
