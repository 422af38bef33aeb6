"""Exceptions for bad user input.

Every error a user can cause (a bad parameter value, a malformed track file, a
wrong configuration key) is raised as a subclass of :class:`UserError`.  The
command-line interface prints such an error as one line on stderr and exits
with status 2; anything else is a bug and keeps its traceback.
"""


class UserError(ValueError):
    """Bad input from the user; the message names what is wrong and what is allowed."""


class ParameterError(UserError):
    """A vehicle or run parameter is unknown or outside its allowed range."""


class TrackError(UserError):
    """A track file or track definition is malformed."""


class StudyError(UserError):
    """A study configuration or design that cannot be run or analysed."""


class OutputError(UserError):
    """An output file cannot be written: its folder is missing, read-only or full; the
    message names the folder and the reason."""
