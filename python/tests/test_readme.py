"""The README's Python section runs as written: its code blocks in order, in one
namespace, the client's beside a plant server of its own (the service name swapped
for a unique one)."""

import re

from support import WORKSPACE, Server, unique_service


def python_blocks():
    text = (WORKSPACE / "README.md").read_text()
    section = text.split("\n## Using Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_readmes_python_examples_run():
    blocks = python_blocks()
    assert len(blocks) >= 6, "run, plant, batch, closed forms, client and gym examples"
    server = Server(unique_service("readme"))
    try:
        namespace = {}
        for block in blocks:
            code = block.replace('"attitude/plant"', repr(server.service))
            exec(compile(code, "README.md", "exec"), namespace)
    finally:
        server.stop()
    assert namespace["rows"].shape == (1000, len(namespace["t"]), 2)
    # The snapshot taken on the server after 1000 steps of 10 ms restored here.
    assert abs(namespace["local"].time - 10.0) < 1e-9
    assert 0.0 <= namespace["info"]["attitude_error"] <= 3.1416
