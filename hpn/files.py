"""Reading the files a user hands us: regular files only, under a size cap, UTF-8, JSON without repeated keys.

Problem files (:func:`hpn.kitchens.load_problem`), frames files
(:func:`hpn.world.trace.load_frames`) and benchmark results files
(``--resume``) all come through :func:`read_text_file`, so a FIFO, a device,
a huge file or a file in another encoding is refused the same way, naming
the file, before anything is parsed.
"""

from __future__ import annotations

import codecs
import math
import os
import stat
from typing import Any

from hpn.errors import InvalidInput

__all__ = ["read_text_file", "show_value", "unique_keys"]


def show_value(value: Any, width: int = 60) -> str:
    """``repr`` of a value for a message, at most ``width`` characters (a user's file may hold anything).

    Also for values whose repr would fail: an integer of thousands of digits
    (``repr`` raises past 4300) is shown by its length, a value nested a
    thousand deep by saying so.
    """
    if isinstance(value, int) and value.bit_length() > 200:
        return f"an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits"
    try:
        text = repr(value)
    except RecursionError:
        return "a value nested too deeply to show"
    return text if len(text) <= width else text[:width - 3] + "..."


def _size(n: int) -> str:
    return f"{n // 2**20} MiB" if n % 2**20 == 0 else f"{n} bytes"


def read_text_file(path: str | os.PathLike[str], *, limit: int, what: str,
                   error: type[InvalidInput] = InvalidInput) -> str:
    """Return the text of a regular UTF-8 file of at most ``limit`` bytes; ``error`` naming ``path`` otherwise.

    Symbolic links are followed; what they end at must be a regular file, so a
    FIFO (which would block until a writer comes), a device (``/dev/zero``
    never ends) or a folder is refused without reading it. The file is opened
    without blocking and checked through its open descriptor, so it cannot be
    swapped for a FIFO between the check and the read. A UTF-8 byte-order
    mark (Windows editors write one) is dropped; UTF-16 or Latin-1 text is
    refused, saying what it looks like. ``what`` names the file in messages
    (``"problem file"``).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise error(f"a {what} is a file path, got {show_value(path)}")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except OSError as e:
        raise error(f"{path}: cannot read the {what} ({e.strerror or e})") from None
    except ValueError:  # a NUL character in the path
        raise error(f"a {what} is a file path, got {show_value(path)} (it holds a NUL character)") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = ("a folder" if stat.S_ISDIR(info.st_mode) else "a FIFO" if stat.S_ISFIFO(info.st_mode)
                    else "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else "a socket")
            raise error(f"{path}: not a regular file ({kind}); a {what} is a regular file")
        if info.st_size > limit:
            raise error(f"{path}: larger than {_size(limit)}, the most a {what} may hold")
        chunks: list[bytes] = []
        size = 0
        while size <= limit:  # one byte more than allowed tells a file that grew since fstat
            chunk = os.read(fd, limit + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as e:
        raise error(f"{path}: cannot read the {what} ({e.strerror or e})") from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > limit:
        raise error(f"{path}: larger than {_size(limit)}, the most a {what} may hold")
    if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise error(f"{path}: UTF-16 text (it starts with a UTF-16 byte-order mark); save the {what} as UTF-8")
    data = data.removeprefix(codecs.BOM_UTF8)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(f"{path}: not UTF-8 text (byte {e.start} is 0x{data[e.start]:02x}: {e.reason}); "
                    f"save the {what} as UTF-8") from None


def unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """Return the pairs of a JSON object as a dict; InvalidInput naming a key given twice.

    The ``object_pairs_hook`` of :func:`json.loads`: plain JSON lets the last
    of two equal keys win silently, TOML refuses them, and so do we.
    """
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise InvalidInput(f"duplicate key {show_value(key)} (each key may appear once in an object)")
        out[key] = value
    return out
