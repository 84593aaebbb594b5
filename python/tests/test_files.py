"""regen through the pinned CasADi, and the stubs against the native module."""

from __future__ import annotations

import ast

import pytest

import rspm
import rspm._rspm as native
from conftest import REPOSITORY


def test_regen_writes_the_committed_graphs(repository, tmp_path, monkeypatch):
    monkeypatch.chdir(repository)
    report = rspm.regen("models/ankle-3rcc.toml", tmp_path)
    assert "ankle-3rcc: terms:" in report
    for name in ["ankle-3rcc.json", "ankle-3rcc.parametric.json"]:
        assert (tmp_path / name).read_bytes() == (repository / "generated" / name).read_bytes(), name


def test_regen_names_a_bad_model_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("schema = 1\n")
    with pytest.raises(rspm.RegenError, match="bad.toml"):
        rspm.regen(bad, tmp_path / "out")


def test_the_stubs_declare_every_public_name_and_method():
    stubs = ast.parse((REPOSITORY / "python/rspm/_rspm.pyi").read_text())
    declared = {}
    for node in stubs.body:
        if isinstance(node, ast.ClassDef):
            declared[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")}
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            declared[node.target.id] = set()
    public = {n for n in dir(native) if not n.startswith("_")}
    assert public <= set(declared), public - set(declared)
    for name in public:
        obj = getattr(native, name)
        if isinstance(obj, type) and not issubclass(obj, Exception):
            methods = {m for m in vars(obj) if not m.startswith("_")}
            assert methods == declared[name], (name, methods ^ declared[name])
    assert set(rspm.__all__) == public
