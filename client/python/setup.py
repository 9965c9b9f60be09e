"""Builds the objmem Python package: the hand-written client (objmem/) and
the objmem.v1 messages and stubs, generated here from the one
proto/objmem/v1/perceptual_memory.proto (never committed). The metadata is
in pyproject.toml; the version is the project's, from CMakeLists.txt.

Environment: OBJMEM_PROTO_DIR (default ../../proto beside this file),
PROTOC (default protoc), GRPC_PYTHON_PLUGIN (default grpc_python_plugin).
"""

import os
import re
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
PROTO_DIR = os.environ.get("OBJMEM_PROTO_DIR", os.path.join(HERE, "..", "..", "proto"))
PROTO = "objmem/v1/perceptual_memory.proto"


def project_version():
    path = os.path.join(HERE, "..", "..", "CMakeLists.txt")
    with open(path, encoding="utf-8") as f:
        match = re.search(r"project\(objmem VERSION ([0-9.]+)", f.read())
    if not match:
        raise RuntimeError("no `project(objmem VERSION ...)` in " + path)
    return match.group(1)


def tool(variable, default):
    path = shutil.which(os.environ.get(variable, default))
    if path is None:
        raise RuntimeError(
            "%s not found (set %s): Debian's protobuf-compiler and "
            "protobuf-compiler-grpc have it" % (default, variable))
    return path


class BuildWithStubs(build_py):
    """build_py, then protoc writes objmem/v1/*_pb2*.py into the build."""

    def run(self):
        super().run()
        out = os.path.join(self.build_lib, "objmem", "v1")
        os.makedirs(out, exist_ok=True)
        subprocess.check_call([
            tool("PROTOC", "protoc"), "--proto_path=" + PROTO_DIR,
            "--python_out=" + self.build_lib, "--grpc_out=" + self.build_lib,
            "--plugin=protoc-gen-grpc=" + tool("GRPC_PYTHON_PLUGIN", "grpc_python_plugin"),
            os.path.join(PROTO_DIR, PROTO)])
        open(os.path.join(out, "__init__.py"), "a").close()


setup(version=project_version(), cmdclass={"build_py": BuildWithStubs})
