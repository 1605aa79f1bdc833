"""The cluster helpers: the filter that keeps distributed's Ctrl-C race out of the terminal."""

import logging
import sys

from pipelines.runs.cluster import SyncCancelRace, _filter_sync_cancel_race


def _record(filename: str) -> logging.LogRecord:
    """The record tornado logs when a callback named ``cancel`` in ``filename`` reads an unassigned variable."""
    namespace: dict = {}
    exec(compile("def cancel():\n    future\n", filename, "exec"), namespace)  # noqa: S102 - a frame with that file name
    try:
        namespace["cancel"]()
    except NameError:
        exc_info = sys.exc_info()
    return logging.LogRecord("tornado.application", logging.ERROR, filename, 1, "Exception in callback", None, exc_info)


def test_only_distributeds_sync_cancel_name_error_is_dropped():
    race = SyncCancelRace()
    assert race.filter(_record("/venv/lib/python3.11/site-packages/distributed/utils.py")) is False
    assert race.filter(_record("/venv/lib/python3.11/site-packages/distributed/client.py")) is True
    assert race.filter(_record("/work/pipelines/runs/campaign.py")) is True
    plain = logging.LogRecord("tornado.application", logging.ERROR, "x", 1, "no exception", None, None)
    assert race.filter(plain) is True
    try:
        raise ValueError("another error")
    except ValueError:
        other = logging.LogRecord("tornado.application", logging.ERROR, "x", 1, "other", None, sys.exc_info())
    assert race.filter(other) is True


def test_the_filter_is_installed_once_on_tornados_error_logger():
    log = logging.getLogger("tornado.application")
    _filter_sync_cancel_race()
    _filter_sync_cancel_race()
    assert sum(isinstance(existing, SyncCancelRace) for existing in log.filters) == 1
