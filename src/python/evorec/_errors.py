"""evorec's errors: one class per exit code of the CLI (interface.md), all under evorec.Error.

Each carries the CLI's message (``str(e)``) and its exit code (``e.exit_code``); the classes
also derive from the Python exception a caller would expect (bad values are ValueErrors, missing
files OSErrors, ...), so ``except ValueError`` works as well as ``except evorec.Error``.
"""


class Error(Exception):
    """An evorec failure; ``exit_code`` is the code the CLI exits with for it."""

    exit_code = 70

    def __init__(self, message, exit_code=None):
        super().__init__(message)
        self.message = message
        if exit_code is not None:
            self.exit_code = exit_code


class UsageError(Error, ValueError):
    """A bad option value or combination (CLI exit 64)."""

    exit_code = 64


class DataError(Error, ValueError):
    """Bad input data: a malformed file, an unusable model, points of a wrong shape (65)."""

    exit_code = 65


class NoInputError(Error, OSError):
    """An input missing or unreadable (66)."""

    exit_code = 66


class UnavailableError(Error, RuntimeError):
    """The requested backend (or a part this build lacks) is unavailable (69)."""

    exit_code = 69


class InternalError(Error, RuntimeError):
    """An internal or kernel error (70)."""

    exit_code = 70


class CantCreateError(Error, OSError):
    """An output cannot be created (73)."""

    exit_code = 73


class WriteError(Error, OSError):
    """An I/O error while writing (74)."""

    exit_code = 74


class ResourceError(Error, MemoryError):
    """Resources (memory) exhausted after every fallback (75)."""

    exit_code = 75


class InterruptedRun(Error):
    """The run was interrupted (130)."""

    exit_code = 130


_BY_CODE = {c.exit_code: c for c in (UsageError, DataError, NoInputError, UnavailableError,
                                     InternalError, CantCreateError, WriteError, ResourceError,
                                     InterruptedRun)}


def error_for(exit_code, message):
    """The exception for a C++ error of this exit code (used by the extension module)."""
    cls = _BY_CODE.get(exit_code, Error)
    return cls(message, exit_code)


for _cls in (Error, *_BY_CODE.values()):
    _cls.__module__ = "evorec"  # shown as evorec.DataError, where users catch it
