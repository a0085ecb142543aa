"""Consistent Overhead Byte Stuffing: encodes bytes so that they contain no 0x00.

`encode` never emits 0x00, so a 0x00 can end a frame; `decode` raises `CobsError` on
input no encoder could have produced (a zero byte, or a code byte pointing past the end).
"""

from __future__ import annotations


class CobsError(ValueError):
    """Malformed COBS data."""


def encode(data: bytes) -> bytes:
    """COBS-encodes `data` (without the trailing 0x00 delimiter)."""
    out = bytearray([0])
    code_index, code = 0, 1
    for position, byte in enumerate(data):
        if byte:
            out.append(byte)
            code += 1
        if not byte or code == 0xFF:
            out[code_index] = code
            code = 1
            if not byte or position + 1 < len(data):
                code_index = len(out)
                out.append(0)
            else:  # a full block ends the data: no empty block after it (canonical form)
                code_index = None
    if code_index is not None:
        out[code_index] = code
    return bytes(out)


def decode(data: bytes) -> bytes:
    """Inverts `encode`; raises CobsError on malformed input."""
    out = bytearray()
    index, length = 0, len(data)
    while index < length:
        code = data[index]
        if code == 0:
            raise CobsError(f"zero byte at offset {index}")
        end = index + code
        if end > length:
            raise CobsError(f"code {code} at offset {index} runs past the end ({length} bytes)")
        block = data[index + 1:end]
        if 0 in block:
            raise CobsError(f"zero byte inside the block at offset {index}")
        out += block
        index = end
        if code != 0xFF and index < length:
            out.append(0)
    return bytes(out)
