"""attitude._wire, the message layouts attitude.remote writes and reads, is the C
header's (ipc/include/attitude_plant.h, generated from ipc/src/payload.rs and checked
against it by ipc/tests/wire_layout.rs): the same fields in the same order, and a C
program compiled against the header reports every struct's size and alignment and
every field's offset and size as the Python record types have them, and every
constant (limits, statuses, request kinds) as Python has it."""

import re
import subprocess

import pytest

from attitude import _wire
from support import WORKSPACE

HEADER = WORKSPACE / "ipc" / "include" / "attitude_plant.h"


def screaming(name: str) -> str:
    """``CamelCase`` as ``CAMEL_CASE``."""
    return re.sub(r"(?<!^)([A-Z])", r"_\1", name).upper()


def python_constants():
    """Every constant of _wire by its C name."""
    constants = {
        f"ATTITUDE_{n}": getattr(_wire, n)
        for n in ("PROTOCOL_VERSION", "MAX_INPUTS", "MAX_OUTPUTS", "MAX_VARIABLES", "MAX_OVERRIDES")
        + ("MAX_BATCH", "MAX_BULK_VALUES", "NAME_LEN", "MESSAGE_LEN")
    }
    constants.update({f"ATTITUDE_STATUS_{screaming(n)}": code for code, n in enumerate(_wire.STATUSES)})
    constants.update({f"ATTITUDE_STEP_KIND_{screaming(n)}": c for n, c in _wire.STEP_KINDS.items()})
    constants.update({f"ATTITUDE_CONTROL_KIND_{screaming(n)}": c for n, c in _wire.CONTROL_KINDS.items()})
    return constants


def python_layout():
    """``key value`` pairs as the C program prints them."""
    out = {}
    for c_name, record in _wire.C_STRUCTS.items():
        out[f"{c_name}.size"] = record.itemsize
        out[f"{c_name}.align"] = record.alignment
        for field in record.names:
            field_type, offset = record.fields[field][:2]
            out[f"{c_name}.{field}.offset"] = offset
            out[f"{c_name}.{field}.size"] = field_type.itemsize
    out.update(python_constants())
    return out


def test_the_python_records_declare_the_headers_fields_in_order():
    header = HEADER.read_text()
    for c_name, record in _wire.C_STRUCTS.items():
        body = re.search(r"typedef struct %s \{(.*?)\} %s;" % (c_name, c_name), header, re.S)
        assert body, f"{c_name} is not in the header"
        fields = re.findall(r"(\w+)(?:\[[^\]]*\])*;", body.group(1))
        assert list(record.names) == fields, c_name
        assert record.isalignedstruct, c_name


def test_the_header_compiled_lays_every_field_out_as_the_python_records(tmp_path):
    wanted = python_layout()
    lines = []
    for c_name, record in _wire.C_STRUCTS.items():
        lines.append(f'    printf("{c_name}.size %zu\\n{c_name}.align %zu\\n", sizeof({c_name}), alignof({c_name}));')
        for field in record.names:
            lines.append(
                f'    printf("{c_name}.{field}.offset %zu\\n{c_name}.{field}.size %zu\\n", '
                f"offsetof({c_name}, {field}), sizeof((({c_name} *)0)->{field}));"
            )
    for name in python_constants():
        lines.append(f'    printf("{name} %lld\\n", (long long){name});')
    program = "\n".join(
        [
            "#include <stdalign.h>",
            "#include <stddef.h>",
            "#include <stdio.h>",
            '#include "attitude_plant.h"',
            "int main(void) {",
            *lines,
            "    return 0;",
            "}",
        ]
    )
    source, exe = tmp_path / "wire.c", tmp_path / "wire"
    source.write_text(program)
    built = subprocess.run(
        ["gcc", "-std=c11", "-Wall", "-Werror", "-I", str(HEADER.parent), str(source), "-o", str(exe)],
        capture_output=True,
        text=True,
    )
    if built.returncode != 0:
        pytest.fail(f"a Python field or constant is not in the header:\n{built.stderr}")
    printed = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    got = {k: int(v) for k, v in (line.rsplit(" ", 1) for line in printed.splitlines())}
    differences = [f"{k}: C {got[k]}, Python {v}" for k, v in wanted.items() if got[k] != v]
    assert not differences, "\n".join(differences)
