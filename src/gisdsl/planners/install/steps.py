"""Build steps the recipes share: gisdsl's patches in order, and an optimised CMake build
of one target."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Sequence

from gisdsl.planners.install.recipe import BuildContext, BuildFailed, patches_for

# -O2 and nothing else: no debug information, no coverage or profiling instrumentation,
# assertions kept as upstream wrote them. -std=gnu++14: the 2010s sources of POPF and
# OPTIC use std::binary_function/mem_fun and friends, which g++ 12's default (C++17) drops.
OPTIMISED = "-O2"
CXX14 = "-std=gnu++14"


def apply_patches(ctx: BuildContext, name: str) -> None:
    """Apply every `patches/NAME-*.patch`, in order."""
    found = patches_for(name)
    if found:
        ctx.stage(f"applying {len(found)} patch{'es' if len(found) != 1 else ''}")
    for patch in found:
        ctx.apply_patch(patch)


def cmake_target(ctx: BuildContext, source_dir: Path, target: str,
                 cxx_flags: Sequence[str] = (OPTIMISED, CXX14),
                 options: Sequence[str] = ()) -> Path:
    """Configure `source_dir` with CMake (no build type: exactly `cxx_flags`) and build one
    target with `ctx.jobs` jobs; return the build folder."""
    build = ctx.source.parent / f"build-{target}"
    flags = " ".join(cxx_flags)
    ctx.flags["CXXFLAGS"] = flags
    ctx.flags["cmake"] = " ".join(["-DCMAKE_BUILD_TYPE=", *options])
    ctx.stage("configuring (cmake)")
    ctx.run(["cmake", "-S", source_dir, "-B", build, "-DCMAKE_BUILD_TYPE=",
             f"-DCMAKE_CXX_COMPILER={ctx.cxx}", f"-DCMAKE_C_COMPILER={ctx.cc}",
             f"-DCMAKE_CXX_FLAGS={flags}", *options])
    ctx.stage(f"compiling {target} ({ctx.jobs} job{'s' if ctx.jobs != 1 else ''})")
    ctx.run(["cmake", "--build", build, "--target", target, "--", f"-j{ctx.jobs}"])
    return build


def install_file(ctx: BuildContext, built: Path, relative: str, mode: int = 0o755) -> str:
    """Copy a built file into the prefix at `relative`; the relative path, for the manifest."""
    if not built.is_file():
        raise BuildFailed(f"the build did not make {built.name}")
    target = ctx.prefix / relative
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(built, target)
    target.chmod(mode)
    return relative
