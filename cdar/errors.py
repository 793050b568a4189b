"""The exceptions cdar raises for bad input (and for a feature whose extra is not installed).

Every one of them carries a one-line message naming the problem; the command
line edges (``cdar.run``, ``cdar.validate``) print it and exit non-zero
without a traceback (:func:`report_error`).
"""

import sys


class CdarError(Exception):
    """Bad input to cdar: the message is one line that names the problem."""


class InstanceError(CdarError):
    """An instance that is malformed or geometrically infeasible."""


class FormatError(CdarError):
    """A file that is not valid JSON or does not follow its cdar format."""


class GenerationError(CdarError):
    """Generator parameters that cannot be realised (density too high, n < 1...)."""


class PlannerError(CdarError):
    """A planner asked to do something it cannot (bad budget, unsupported instance)."""


class MissingExtraError(CdarError, ModuleNotFoundError):
    """A feature whose packages come with one of cdar's pip extras, which is not installed.

    Also an import error, so ``import cdar.run`` without the ``cli`` extra fails as imports do.

    >>> print(MissingExtraError("matplotlib", "viz"))
    matplotlib is not installed: it comes with pip install 'cdar[viz]'
    """

    def __init__(self, module: str | None, extra: str) -> None:
        package = (module or "a package").partition(".")[0]  # what pip installs: matplotlib, not matplotlib.axes
        super().__init__(f"{package} is not installed: it comes with pip install 'cdar[{extra}]'")
        self.name = package


#: The exit status of a command-line tool stopped by Ctrl-C (SIGINT), as shells report a command the signal ended.
INTERRUPTED = 130

#: The exit status of a command-line tool given bad input (1 is each tool's own "no": an invalid plan, a crashed job).
BAD_INPUT = 2


def first_line(problem: BaseException | str) -> str:
    r"""The first line of ``problem``'s text (an exception without a text: its type's name).

    >>> first_line(OSError("no route to host\nretrying")), first_line(TimeoutError())
    ('no route to host', 'TimeoutError')
    """
    text = str(problem).strip()
    return text.splitlines()[0].strip() if text else type(problem).__name__


def report_error(problem: BaseException | str) -> int:
    """Print ``error: <problem>`` (one line) on stderr, the one way the command-line tools report a problem;
    return :data:`BAD_INPUT`, the status to exit with."""
    print(f"error: {first_line(problem)}", file=sys.stderr)
    return BAD_INPUT
