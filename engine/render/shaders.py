"""Loading the GLSL 330 sources that sit next to this module."""

from __future__ import annotations

from functools import cache
from importlib.resources import files
from pathlib import Path

import moderngl

SHADER_DIR = Path(str(files("snhc.engine.render")))  # packaged GLSL


@cache
def source(name: str) -> str:
    return (SHADER_DIR / name).read_text()


def uniform(prog: moderngl.Program, name: str) -> moderngl.Uniform:
    """The program's uniform `name` (a KeyError if the compiler dropped it as unused)."""
    member = prog[name]
    if not isinstance(member, moderngl.Uniform):
        raise TypeError(f"{name} is a {type(member).__name__}, not a uniform")
    return member


def program(
    ctx: moderngl.Context, vertex: str, fragment: str, include: tuple[str, ...] = (),
    **defines: int
) -> moderngl.Program:
    """Compile `vertex` and `fragment` (file names) with `#define NAME VALUE` lines and the
    `include` files (functions both stages share) prepended."""
    header = ("#version 330 core\n" + "".join(f"#define {k} {v}\n" for k, v in defines.items())
              + "".join(source(name) for name in include))
    return ctx.program(
        vertex_shader=header + source(vertex), fragment_shader=header + source(fragment)
    )
