"""The tool never loses a user's data: it writes only its own files, atomically, replaces or removes
only what its record (MANIFEST.json, a SHA-256 per file) says it wrote and nobody changed since, and
a run that fails writes nothing. Also where output goes without --out."""
import hashlib
import json
import os
import shutil

import pytest
from paths import GENERATED, ROOT

from derive import output
from derive.__main__ import default_out, main, parser
from derive.backends import base as backend_base
from derive.output import MANIFEST, OutputError, Run, diff_tree, plan_tree, write_tree

TINY = """
name = "tiny"
parameters = ["g"]
gravity = [0, "-g", 0]

[[links]]
joint = "R"
theta = "q"
d = 0
a = 0.5
alpha = 0
"""
TINY_FILES = ("c/tiny.c", "c/tiny.h", "python/tiny.py", "latex/tiny.tex", MANIFEST)


def snapshot(folder) -> dict:
    """Every file under `folder` (hidden ones and .git included) as {relative path: bytes}."""
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def user_folder(tmp_path):
    """A user's project: a git repository, their own C file and the description file itself."""
    (tmp_path / ".git" / "objects").mkdir(parents=True)
    (tmp_path / ".git" / "HEAD").write_text("ref: refs/heads/main\n")
    (tmp_path / ".git" / "objects" / "ab").write_bytes(b"\x78\x9c\x00binary")
    (tmp_path / "app.c").write_text("int main(void) { return 0; }\n")
    (tmp_path / "tiny.toml").write_text(TINY)
    return tmp_path


def derive_tiny(folder, *args) -> int:
    return main([str(folder / "tiny.toml"), "--out", str(folder), *args])


def test_out_into_a_users_folder_keeps_every_file_of_theirs(tmp_path, capsys):
    folder = user_folder(tmp_path)
    before = snapshot(folder)
    assert derive_tiny(folder) == 0
    after = snapshot(folder)
    assert {rel: after[rel] for rel in before} == before  # .git, app.c and tiny.toml untouched
    assert set(after) - set(before) == set(TINY_FILES)
    # a second run recognises its own files and changes nothing
    assert derive_tiny(folder) == 0
    assert snapshot(folder) == after
    assert "wrote 0 of 5 files" in capsys.readouterr().out


def test_the_readmes_command_adds_a_robot_beside_the_shipped_files(tmp_path, monkeypatch):
    shutil.copytree(GENERATED, tmp_path / "generated", ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "tiny.toml").write_text(TINY)
    shipped = snapshot(tmp_path / "generated")
    monkeypatch.chdir(tmp_path)
    assert main(["tiny.toml"]) == 0  # no --out: ./generated
    after = snapshot(tmp_path / "generated")
    assert all(after[rel] == data for rel, data in shipped.items() if rel != MANIFEST)
    assert set(after) - set(shipped) == set(TINY_FILES) - {MANIFEST}
    records = json.loads(after[MANIFEST])["robots"]
    assert records["tiny"]["shipped"] is False
    assert records["scara"] == json.loads(shipped[MANIFEST])["robots"]["scara"]


def shipped_run() -> Run:
    """What a fresh run of every shipped robot produces, read from the checked-in generated/ (which
    test_derive_cli proves fresh), so that these tests need not derive them."""
    records = json.loads((GENERATED / MANIFEST).read_text())["robots"]
    outputs = {name: {rel: (GENERATED / rel).read_bytes() if rel.endswith(".png") else (GENERATED / rel).read_text()
                      for rel in record["files"]} for name, record in records.items() if record["shipped"]}
    sources = {name: (record["source"], record["source_sha256"]) for name, record in records.items()
               if record["shipped"]}
    return Run(outputs, set(outputs), all_shipped=True, sources=sources)


def test_check_of_the_shipped_robots_ignores_other_robots_but_not_stale_shipped_files(tmp_path):
    out = tmp_path / "generated"
    shutil.copytree(GENERATED, out, ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "tiny.toml").write_text(TINY)
    assert main([str(tmp_path / "tiny.toml"), "--out", str(out)]) == 0
    assert diff_tree(out, plan_tree(out, shipped_run(), force=True).tree) == ""  # what `make check-generated` compares
    (out / "c" / "tiny.c").write_text("edited by its owner\n")
    assert diff_tree(out, plan_tree(out, shipped_run(), force=True).tree) == ""
    (out / "c" / "scara.h").write_text("stale\n")
    assert "fresh/c/scara.h" in diff_tree(out, plan_tree(out, shipped_run(), force=True).tree)


def test_a_shipped_robot_that_is_gone_has_its_unchanged_files_removed(tmp_path):
    # a run of every shipped robot replaces the records of every robot recorded as shipped
    run = Run({"old": {"c/old.h": "old\n"}, "user": {"c/user.h": "mine\n"}}, {"old"}, all_shipped=True)
    write_tree(plan_tree(tmp_path, run))
    write_tree(plan_tree(tmp_path, Run({"new": {"c/new.h": "new\n"}}, {"new"}, all_shipped=True)))
    assert sorted(snapshot(tmp_path)) == ["MANIFEST.json", "c/new.h", "c/user.h"]
    assert set(json.loads((tmp_path / MANIFEST).read_text())["robots"]) == {"new", "user"}


def record(folder, robot, rel, recorded: bytes, content: bytes):
    """Add `rel` to `robot`'s record in folder's manifest with the hash of `recorded`, the file holding `content`."""
    manifest = json.loads((folder / MANIFEST).read_text())
    manifest["robots"][robot]["files"][rel] = hashlib.sha256(recorded).hexdigest()
    (folder / MANIFEST).write_text(json.dumps(manifest))
    (folder / rel).parent.mkdir(parents=True, exist_ok=True)
    (folder / rel).write_bytes(content)


def test_a_stale_file_of_its_own_is_removed_and_one_the_user_edited_is_kept(tmp_path, capsys):
    folder = user_folder(tmp_path)
    assert derive_tiny(folder) == 0
    # as if an earlier version had written two more files for tiny, one edited since
    record(folder, "tiny", "c/tiny_old.c", b"old output\n", b"old output\n")
    record(folder, "tiny", "c/tiny_edited.c", b"old output\n", b"old output, edited by the user\n")
    assert derive_tiny(folder) == 0
    assert not (folder / "c" / "tiny_old.c").exists()
    assert (folder / "c" / "tiny_edited.c").read_bytes() == b"old output, edited by the user\n"
    assert "kept" in capsys.readouterr().out
    files = json.loads((folder / MANIFEST).read_text())["robots"]["tiny"]["files"]
    assert sorted(files) == sorted(set(TINY_FILES) - {MANIFEST})  # the kept file is the user's now


def test_a_failing_run_writes_nothing(tmp_path, monkeypatch):
    folder = user_folder(tmp_path)
    assert derive_tiny(folder) == 0
    (folder / "tiny.toml").write_text(TINY.replace("a = 0.5", "a = 0.7"))  # every output would change
    before = snapshot(folder)
    original = backend_base.render

    def broken(template, model, *args):
        if template.startswith("latex/"):  # the last file of the robot: the others are rendered already
            raise RuntimeError("template error injected by the test")
        return original(template, model, *args)

    monkeypatch.setattr(backend_base, "render", broken)
    with pytest.raises(RuntimeError, match="injected"):
        derive_tiny(folder)
    assert snapshot(folder) == before


def test_a_file_in_the_way_that_is_not_the_tools_is_an_error_and_kept(tmp_path, capsys):
    folder = user_folder(tmp_path)
    (folder / "c").mkdir()
    (folder / "c" / "tiny.h").write_text("/* the user's own header */\n")
    before = snapshot(folder)
    assert derive_tiny(folder) == 2
    err = capsys.readouterr().err
    assert "c/tiny.h" in err and "--force" in err and "Traceback" not in err
    assert snapshot(folder) == before  # nothing written, not even the files that were free
    assert derive_tiny(folder, "--force") == 0
    assert (folder / "c" / "tiny.h").read_text().startswith("/*\n * Generated by scara-derive")


def test_a_manifest_that_is_not_the_tools_is_kept(tmp_path, capsys):
    folder = user_folder(tmp_path)
    (folder / MANIFEST).write_text('{"name": "my web app"}\n')
    before = snapshot(folder)
    assert derive_tiny(folder) == 2
    assert "MANIFEST.json is not scara-derive's" in capsys.readouterr().err
    assert snapshot(folder) == before


def test_an_interrupted_write_leaves_every_file_old_or_new_and_is_recognised_after(tmp_path, monkeypatch, capsys):
    folder = user_folder(tmp_path / "interrupted")
    assert derive_tiny(folder) == 0
    (folder / "tiny.toml").write_text(TINY.replace("a = 0.5", "a = 0.7"))
    reference = tmp_path / "reference"  # the same two runs, uninterrupted
    shutil.copytree(folder, reference)
    assert derive_tiny(reference) == 0
    old, new = snapshot(folder), snapshot(reference)
    changed = [rel for rel in new if new[rel] != old.get(rel)]
    assert len(changed) >= 3
    replace = os.replace
    calls = []

    def interrupted(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        replace(src, dst)

    monkeypatch.setattr(os, "replace", interrupted)
    assert derive_tiny(folder) == 1
    assert "No space left on device" in capsys.readouterr().err
    state = snapshot(folder)
    assert set(state) == set(old)  # no temporary file left behind
    assert all(state[rel] in (old[rel], new[rel]) for rel in state)
    assert 0 < sum(state[rel] == new[rel] for rel in changed) < len(changed)
    # the rerun recognises its old files by the record and its new ones by their content
    monkeypatch.setattr(os, "replace", replace)
    assert derive_tiny(folder) == 0
    assert snapshot(folder) == new


def test_out_naming_a_file_is_a_clear_error(tmp_path, capsys):
    (tmp_path / "tiny.toml").write_text(TINY)
    (tmp_path / "notes.txt").write_text("mine\n")
    assert main([str(tmp_path / "tiny.toml"), "--out", str(tmp_path / "notes.txt")]) == 2
    err = capsys.readouterr().err
    assert "is a file, not a folder" in err and "Traceback" not in err
    assert (tmp_path / "notes.txt").read_text() == "mine\n"
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "c").write_text("a file where the tool needs a folder\n")
    assert main([str(tmp_path / "tiny.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "in the way" in capsys.readouterr().err
    assert sorted(snapshot(tmp_path / "out")) == ["c"]


def test_two_robots_of_one_run_may_not_write_the_same_file(tmp_path, capsys):
    (tmp_path / "a.toml").write_text(TINY)
    (tmp_path / "b.toml").write_text(TINY)
    assert main([str(tmp_path / "a.toml"), str(tmp_path / "b.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "produces c/tiny.h" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_default_output_folders_and_help(tmp_path, monkeypatch):
    assert default_out([]) == ROOT / "generated"  # a source checkout: the shipped robots go to its generated/
    monkeypatch.chdir(tmp_path)
    assert default_out(["tiny.toml"]).resolve() == tmp_path / "generated"
    assert str(ROOT / "generated") in "".join(parser().format_help().split())  # argparse wraps at hyphens


def test_plan_refuses_nothing_it_need_not(tmp_path):
    # identical content at an unrecorded path is no conflict: there is nothing to overwrite
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "x.h").write_text("same\n")
    plan = plan_tree(tmp_path, Run({"x": {"c/x.h": "same\n"}}, set(), False))
    assert sorted(plan.writes) == [MANIFEST]
    with pytest.raises(OutputError):
        plan_tree(tmp_path, Run({"x": {"c/x.h": "other\n"}}, set(), False))


def test_a_folder_of_the_format_before_hashes_is_taken_over(tmp_path):
    # MANIFEST.json listed the files without hashes: those files are the tool's, to replace
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "x.h").write_text("old output\n")
    (tmp_path / MANIFEST).write_text(json.dumps({"generator": "python -m derive (make derive)",
                                                 "files": ["MANIFEST.json", "c/x.h"]}))
    write_tree(plan_tree(tmp_path, Run({"x": {"c/x.h": "new output\n"}}, set(), False)))
    assert (tmp_path / "c" / "x.h").read_text() == "new output\n"
    assert json.loads((tmp_path / MANIFEST).read_text())["robots"]["x"]["shipped"] is False


def test_a_damaged_manifest_is_an_error_unless_forced(tmp_path):
    write_tree(plan_tree(tmp_path, Run({"x": {"c/x.h": "out\n"}}, set(), False)))
    (tmp_path / MANIFEST).write_text(json.dumps({"generator": output.MANIFEST_GENERATOR, "robots": {"x": []}}))
    with pytest.raises(OutputError, match="damaged"):
        plan_tree(tmp_path, Run({"x": {"c/x.h": "out\n"}}, set(), False))
    write_tree(plan_tree(tmp_path, Run({"x": {"c/x.h": "out\n"}}, set(), False), force=True))
    assert json.loads((tmp_path / MANIFEST).read_text())["robots"]["x"]["files"]
