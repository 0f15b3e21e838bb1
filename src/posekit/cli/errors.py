"""The error a command reports to its user: a message and exit status 1, no traceback."""


class CommandError(Exception):
    """A bad argument or input file of a ``posekit`` command.

    The message says what was wrong and where (the file, the line and the column for a file),
    and ``main`` prints it as ``posekit COMMAND: error: message``.
    """
