"""The exceptions the native module raises (defined in Python so that they can have two bases)."""


class TrajswarmError(ValueError):
    """An error of the trajswarm library: bad input, an invalid file, a failed evaluation.

    The message is the library's (it names the key, field or option at fault).
    """


class FileNotFound(TrajswarmError, FileNotFoundError):
    """A file that was named does not exist (both a ValueError and a FileNotFoundError)."""


class GpuUnavailable(TrajswarmError):
    """``backend="gpu"`` was asked for, but no usable GPU adapter exists."""
