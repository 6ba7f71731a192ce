"""Repeated warnings of one kind reach each handler once, then one line counts the others (rehabgp.cli.app)."""
from __future__ import annotations

import logging

from rehabgp.cli.app import FoldRepeats


class Collect(logging.Handler):
    def __init__(self):
        super().__init__()
        self.lines: list[str] = []

    def emit(self, record):
        self.lines.append(record.getMessage())


def test_a_kind_of_warning_is_shown_once_per_handler_then_counted():
    logger = logging.getLogger("rehabgp.test_fold")
    logger.propagate = False
    logger.setLevel(logging.INFO)
    console, logfile = Collect(), Collect()
    fold = FoldRepeats()
    for handler in (console, logfile):
        handler.addFilter(fold)
        logger.addHandler(handler)
    try:
        for k in range(5):
            logger.warning("%s: skipped wrist motors", f"program{k}.json")
        logger.warning("another kind")
        logger.info("%s: info passes", "a")
        logger.info("%s: info passes", "b")
        fold.summary()
    finally:
        for handler in (console, logfile):
            logger.removeHandler(handler)
    for handler in (console, logfile):
        assert handler.lines == ["program0.json: skipped wrist motors", "another kind", "a: info passes",
                                 "b: info passes",
                                 "4 more warning(s) of the kind of: program0.json: skipped wrist motors"]
