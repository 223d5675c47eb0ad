"""Just enough of the ELF, PE and Mach-O formats to check what a shipped binary is, without running it.

Read from the format specifications (the System V ABI's ELF header, Microsoft's PE/COFF headers,
Apple's mach-o/loader.h and mach-o/fat.h), independent of the tools that wrote the binaries.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

ELF_MACHINES = {0x3E: "x86_64", 0xB7: "aarch64"}
PE_MACHINES = {0x8664: "x86_64"}
MACHO_CPUS = {0x01000007: "x86_64", 0x0100000C: "arm64"}


def kind(data: bytes) -> tuple[str, str]:
    """(format, architecture) of a shared library: ('elf', 'aarch64'), ('pe', 'x86_64'), ('macho', 'arm64')."""
    if data[:4] == b"\x7fELF":
        assert data[4] == 2 and data[5] == 1, "a 64-bit little-endian ELF file"
        e_type, e_machine = struct.unpack_from("<HH", data, 16)
        assert e_type == 3, "ELF type ET_DYN (a shared object)"
        return "elf", ELF_MACHINES.get(e_machine, hex(e_machine))
    if data[:2] == b"MZ":
        pe = struct.unpack_from("<I", data, 0x3C)[0]
        assert data[pe:pe + 4] == b"PE\0\0"
        machine, _, _, _, _, _, characteristics = struct.unpack_from("<HHIIIHH", data, pe + 4)
        assert characteristics & 0x2000, "IMAGE_FILE_DLL"
        return "pe", PE_MACHINES.get(machine, hex(machine))
    magic = struct.unpack_from("<I", data)[0]
    if magic == 0xFEEDFACF:
        return "macho", MACHO_CPUS.get(struct.unpack_from("<I", data, 4)[0], "?")
    if struct.unpack_from(">I", data)[0] == 0xCAFEBABE:
        return "fat", ",".join(MACHO_CPUS.get(cpu, "?") for cpu, *_ in fat_slices(data))
    raise AssertionError("not a shared library of a known format")


def fat_slices(data: bytes) -> list[tuple[int, int, int, int]]:
    """(cputype, offset, size, align) of each slice of a universal Mach-O file."""
    magic, count = struct.unpack_from(">II", data)
    assert magic == 0xCAFEBABE
    out = []
    for i in range(count):
        cpu, _, offset, size, align = struct.unpack_from(">IIIII", data, 8 + 20 * i)
        out.append((cpu, offset, size, align))
    return out


@dataclass
class MachO:
    """The load commands of a thin 64-bit Mach-O file that matter to a host."""

    cpu: str
    filetype: int
    minimum_os: str = ""
    install_name: str = ""
    dylibs: list[str] = field(default_factory=list)
    signed: bool = False
    exports: set[str] = field(default_factory=set)


def macho(data: bytes) -> MachO:
    magic, cpu, _, filetype, ncmds, _, _, _ = struct.unpack_from("<IIIIIIII", data)
    assert magic == 0xFEEDFACF
    out = MachO(MACHO_CPUS.get(cpu, "?"), filetype)
    at = 32
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", data, at)
        if cmd in (0xC, 0xD):  # LC_LOAD_DYLIB, LC_ID_DYLIB: a name at an offset
            name_at = struct.unpack_from("<I", data, at + 8)[0]
            name = data[at + name_at:at + size].split(b"\0")[0].decode()
            if cmd == 0xC:
                out.dylibs.append(name)
            else:
                out.install_name = name
        elif cmd == 0x32:  # LC_BUILD_VERSION: platform, minos (xxxx.yy.zz)
            minos = struct.unpack_from("<I", data, at + 12)[0]
            out.minimum_os = f"{minos >> 16}.{(minos >> 8) & 0xFF}"
        elif cmd == 0x24:  # LC_VERSION_MIN_MACOSX
            version = struct.unpack_from("<I", data, at + 8)[0]
            out.minimum_os = f"{version >> 16}.{(version >> 8) & 0xFF}"
        elif cmd == 0x1D:  # LC_CODE_SIGNATURE
            out.signed = True
        elif cmd == 0x2:  # LC_SYMTAB: external symbols defined in a section are the exports
            symoff, nsyms, stroff, _ = struct.unpack_from("<IIII", data, at + 8)
            for i in range(nsyms):
                strx, n_type = struct.unpack_from("<IB", data, symoff + 16 * i)
                if n_type & 0x01 and (n_type & 0x0E) == 0x0E:
                    out.exports.add(data[stroff + strx:].split(b"\0")[0].decode().lstrip("_"))
        at += size
    return out
