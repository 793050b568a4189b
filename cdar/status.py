"""The status of a job: what a planner's result and a result row say happened.

>>> Status("timeout") is Status.TIMEOUT, Status.SUCCESS == "success", f"{Status.FAILURE}", [Status.ERROR]
(True, True, 'failure', ['error'])
"""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):
    """A job's status. Each member is its string value wherever it is shown, compared or stored
    (result rows, JSON, messages), so rows written before and after read the same."""

    SUCCESS = "success"  # a plan that passed the validator
    TIMEOUT = "timeout"  # the time or node budget ran out (or a sweep's watchdog killed the job)
    FAILURE = "failure"  # no plan: the planner gave up, or its plan was invalid
    ERROR = "error"  # the planner or the job raised: a bug or bad input, with the exception as message
    INTERRUPTED = "interrupted"  # the user stopped the job (Ctrl-C, SIGINT) before the planner finished

    __str__ = str.__str__
    __repr__ = str.__repr__
    __format__ = str.__format__
