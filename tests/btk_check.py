"""What BTK would say on reading a C3D file: its reader's rules, applied in Python.

BTK (the Biomechanical ToolKit, the library behind Mokka) cannot be installed
here, so the checks its reader makes are transcribed from its source:
Biomechanical-ToolKit/BTKCore, ``Code/IO/btkC3DFileIO.cpp``, ``C3DFileIO::Read``.

- The parameter walk counts bytes: ``totalBytesRead`` starts at 4 (the section's
  first four bytes); each record adds ``|name length| + 1``, then 1 for its id,
  then the value of its next-record pointer. A zero name length adds 1 and
  ends the section; a pointer of 0 ends it after that record, whose body is
  then not counted.
- Unless ``ceil(totalBytesRead / 512)`` equals the block count in the section's
  third byte, BTK warns "The number of blocks to be read in the parameter
  section is different than the number of blocks read".
- Warnings on the way: a parameter's data larger than the space before the
  next record; no room for its description length; a pointer short of the
  record's own end; a pointer past the declared blocks (outside the section, or
  into the data, which stops the walk); parameters of an undefined group.
- A data block before the end of the parameter section: "Bad data first block"
  (an exception: BTK does not read the file).
- Header against parameters: POINT:USED, POINT:SCALE, ANALOG:USED, ANALOG:BITS
  (8, 10, 12, 14 or 16), TRIAL:ACTUAL_START_FIELD and ACTUAL_END_FIELD (not
  when the header's field says 65535).

Only these rules; the messages are BTK's, shortened. Intel and MIPS files.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path


class BTKRefuses(Exception):
    """BTK would throw: the file is not read at all."""


def btk_warnings(path: str | Path) -> list[str]:
    """The warnings BTK's reader would print for ``path`` under the rules above."""
    with open(path, "rb") as fh:
        raw = fh.read(512 * 258)  # the header and the largest possible parameter section
    if len(raw) < 1024 or len(raw) < 512 * raw[0]:
        raise BTKRefuses("no header and parameter section")
    pblock = raw[0]
    base = 512 * (pblock - 1)
    order = ">" if raw[base + 3] == 86 else "<"

    def u16(at: int) -> int:
        return struct.unpack_from(order + "H", raw, at)[0]

    def i8(at: int) -> int:
        return struct.unpack_from("b", raw, at)[0]

    points, analog_values, first, last = u16(2), u16(4), u16(6), u16(8)
    scale = struct.unpack_from(order + "f", raw, 12)[0]
    data_block, per_frame = u16(16), u16(18)
    blocks = raw[base + 2]
    said: list[str] = []
    groups: dict[int, str] = {}
    params: list[tuple[int, str, int, bytes]] = []
    total, overflow_said = 4, False
    while True:
        pos = base + total
        nchars = i8(pos)
        total += abs(nchars) + 1
        if nchars == 0:
            break
        gid = i8(pos + 1)
        total += 1
        if gid == 0:
            raise BTKRefuses("ID equal to 0 in the parameter section")
        name = raw[pos + 2:pos + 2 + abs(nchars)].decode("latin-1").upper()
        at = pos + 2 + abs(nchars)
        offset = u16(at)
        total += offset
        last_entry = offset == 0
        offset -= 2
        at += 2
        if gid < 0:
            offset -= 1 + raw[at]
            groups[-gid] = name
        else:
            ptype, ndims = i8(at), raw[at + 1]
            dims = raw[at + 2:at + 2 + ndims]
            offset -= 2 + ndims
            size = math.prod(dims) * abs(ptype)
            data = raw[at + 2 + ndims:at + 2 + ndims + size]
            if size > offset and not last_entry:
                said.append(f"the data of parameter {name} exceeds the space before the next entry")
                data = b""
            else:
                offset -= size
                if offset != 0:
                    offset -= 1 + raw[at + 2 + ndims + size]
                else:
                    said.append(f"no description length byte for parameter {name}")
            params.append((gid, name, ptype, data))
        if last_entry:
            offset = 0
        if offset < 0:
            said.append("error during the pointing of another parameter|group")
            offset = 0
        if total + offset > blocks * 512:
            if total + offset > (data_block - 2) * 512:
                said.append("the next parameter is pointing in the Data section")
                total = blocks * 512
                break
            if not overflow_said:
                said.append("the next parameter is pointing outside the parameter section")
                overflow_said = True
        if last_entry:
            break
    if any(gid not in groups for gid, *_ in params):
        said.append("some parameters are orphans")
    read_blocks = math.ceil(total / 512)
    if read_blocks != blocks:
        said.append("The number of blocks to be read in the parameter section is different "
                    f"than the number of blocks read ({blocks} declared, {read_blocks} read)")
    if data_block < pblock + read_blocks:
        raise BTKRefuses("Bad data first block")

    values = {(groups.get(gid, "?"), name): (ptype, data) for gid, name, ptype, data in params}

    def ints(group: str, name: str) -> list[int] | None:
        ptype, data = values.get((group, name), (0, b""))
        if ptype == 2 and data:
            return list(struct.unpack(f"{order}{len(data) // 2}H", data))
        if ptype == 4 and data:
            return [int(v) for v in struct.unpack(f"{order}{len(data) // 4}f", data)]
        return None

    used = ints("POINT", "USED")
    if used is not None and used[0] != points:
        said.append("points in the header and POINT:USED differ")
    ptype, data = values.get(("POINT", "SCALE"), (0, b""))
    if ptype == 4 and data and abs(struct.unpack(order + "f", data[:4])[0] - scale) > 1.2e-7:
        said.append("the header's scale and POINT:SCALE differ")
    analog_used = ints("ANALOG", "USED")
    if analog_used is not None and analog_used[0] != analog_values // max(per_frame, 1):
        said.append("analog channels in the header and ANALOG:USED differ")
    bits = ints("ANALOG", "BITS")
    if bits is not None and bits[0] not in (8, 10, 12, 14, 16):
        said.append("unknown analog resolution")
    for name, header_value in (("ACTUAL_START_FIELD", first), ("ACTUAL_END_FIELD", last)):
        words = ints("TRIAL", name)
        if words is not None and len(words) >= 2 and header_value != 65535 \
                and words[1] << 16 | words[0] != header_value:
            said.append(f"the header and TRIAL:{name} differ")
    return said
