"""The README is a user's guide that holds: its commands run, its paths exist, it is short.

Every command the README prints in a ```bash block runs as printed.  The query
examples are run by tests/workflow/test_workflow.py; here the command-line
examples: each line (comments stripped) is run in a fresh directory with this
checkout's package, and must exit 0.  The long ones -- installs, the whole
study, SLURM, the benchmark -- are listed in :data:`SKIPPED` with the reason,
and the placeholder ``passivewalk <command> --help`` is run for every command.

Every repository path the README names exists (the layout section's tree and
every ``docs/...``, ``benchmarks/...`` etc. in the text), the README is at most
:data:`MAX_LINES` lines, and its study config example is a valid plan.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
from conftest import ROOT

README = ROOT / "README.md"

#: The README is a guide, not a notebook: details go to docs/.
MAX_LINES = 300

#: Top-level entries of the repository a path in the text can start with.
TOP = ("src", "tests", "docs", "benchmarks", "scripts", "workflow", "config", ".test", ".ci")

#: Printed commands not run here, and why.
SKIPPED = {
    "python -m pip install -e . && snakemake --cores 2": "installs and runs the main study (~3 min; measured by hand, README)",
    'python -m pip install -e ".[test]" && python -m pytest': "installs and runs this suite",
    'python -m pytest -m "not slow"': "runs this suite's quick loop (the suite itself)",
    'python -m pytest -m "not slurm"': "runs this suite without SLURM (the suite itself)",
    "pip install snakemake-executor-plugin-slurm": "installs a package",
    "export PASSIVEWALK_CACHE_DIR=/shared/scratch/$USER/passivewalk-cache":
        "sets a variable in a cluster user's shell (no output)",
    "snakemake --workflow-profile workflow/profiles/slurm --default-resources slurm_partition=compute "
    "slurm_account=my_project runtime=10 mem_mb=1000":
        "needs a real SLURM cluster (tests/workflow/test_slurm.py runs the profile on a local one)",
    "passivewalk bench": "a benchmark (minutes; measured by benchmarks/, not by tests)",
}


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    out = []
    for block in re.findall(r"^```bash\n(.*?)^```", text, flags=re.M | re.S):
        block = re.sub(r"\s*\\\n\s*", " ", block)    # a command continued with a backslash
        for line in block.splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line and not line.startswith("#"):
                out.append(line)
    return out


def _commands() -> list:
    cases = []
    for cmd in readme_commands():
        if cmd in SKIPPED:
            cases.append(pytest.param(cmd, marks=pytest.mark.skip(reason=SKIPPED[cmd])))
        elif cmd == "passivewalk <command> --help":
            from passivewalk.cli.main import build_parser
            sub = next(a for a in build_parser()._actions if a.choices)
            cases += [f"passivewalk {c} --help" for c in sub.choices]
        else:
            cases.append(cmd)
    return cases


def test_readme_prints_commands():
    cmds = readme_commands()
    assert any(c.startswith("passivewalk basin-slice") and "-0.015" in c for c in cmds)
    assert set(SKIPPED) <= set(cmds), set(SKIPPED) - set(cmds)


@pytest.mark.slow
@pytest.mark.parametrize("cmd", _commands())
def test_readme_command_runs_as_printed(cmd, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), MPLBACKEND="Agg")
    # `passivewalk` is the console script; run it with this interpreter (same package).
    line = re.sub(r"^passivewalk\b", f"{sys.executable} -m passivewalk", cmd)
    r = subprocess.run(line, shell=True, cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, f"{cmd}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    assert r.stdout.strip()


def test_readme_is_short():
    n = len(README.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"README.md has {n} lines (at most {MAX_LINES}); move details to docs/"


_NAME = re.compile(r"(?<![\w./-])([A-Za-z_.][\w.-]*(?:/[\w.-]+)*(?:/|\.(?:py|md|yaml|sh|smk|png|toml)))(?![\w/-])")


def layout_paths(text: str) -> list[str]:
    """Paths named by the layout section's tree, relative to the repository root.

    A line that starts with a name is an entry of the folder above it (the
    nearest less indented folder line, ``.../``); the other names on the line
    (``x.py``, ``y/``, ``a/b.sh``) are in that entry when it is a folder, else
    beside it.  Words without a slash or a known suffix are description.
    """
    block = re.search(r"^## Layout\n.*?^```\n(.*?)^```", text, flags=re.M | re.S).group(1)
    stack: list[tuple[int, str]] = []          # (indent, folder path with trailing /)
    out = []
    for line in block.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        while stack and stack[-1][0] >= indent:
            stack.pop()
        parent = stack[-1][1] if stack else ""
        names = [m.group(1) for m in _NAME.finditer(line.strip())]
        head = _NAME.match(line.strip()) or re.match(r"(\S+)", line.strip())
        here = parent
        if head.start(1) == 0 and (head.group(1) in names or indent == 0):
            entry = parent + head.group(1)
            out.append(entry)
            if entry.endswith("/"):
                stack.append((indent, entry))
                here = entry
            names = names[1:] if names and names[0] == head.group(1) else names
        out += [here + name for name in names]
    return out


def text_paths(text: str) -> list[str]:
    """Repository paths anywhere in the README (``docs/x.md``, ``benchmarks/y.py``, ...).

    Output arguments (``--out STEM``) name files a command writes, not files
    of the repository, and are left out.
    """
    text = re.sub(r"--out \S+", "", text)
    tops = "|".join(re.escape(t) for t in TOP)
    found = re.findall(r"(?<![\w./$~-])((?:%s)/[\w./-]*[\w/])" % tops, text)
    return found + re.findall(r"(?<![\w./-])(README\.md|Snakefile|pyproject\.toml)(?![\w.])", text)


def test_layout_parser_reads_a_tree():
    """The parser resolves entries and the names on their lines (so the test below checks them)."""
    text = ("## Layout\n\n```\nsrc/pkg/\n  a/     one.py, two.py\n         three.py, (x) four/\n"
            "  b.py   text c.md\nTop    the file\ntop/   sub/ d/x.sh\n```\n")
    assert layout_paths(text) == ["src/pkg/", "src/pkg/a/", "src/pkg/a/one.py", "src/pkg/a/two.py",
                                  "src/pkg/a/three.py", "src/pkg/a/four/", "src/pkg/b.py",
                                  "src/pkg/c.md", "Top", "top/", "top/sub/", "top/d/x.sh"]
    assert text_paths("see `docs/a.md` and benchmarks/b.py; --out docs/fig writes") == [
        "docs/a.md", "benchmarks/b.py"]


def test_every_path_the_readme_names_exists():
    text = README.read_text(encoding="utf-8")
    layout, elsewhere = layout_paths(text), text_paths(text)
    assert len(layout) > 50 and "src/passivewalk/infra/cache.py" in layout, layout
    assert "docs/model.md" in elsewhere and "docs/performance.md" in elsewhere
    missing = sorted({p for p in layout + elsewhere if not (ROOT / p).exists()})
    assert not missing, f"README.md names paths that do not exist: {missing}"


def test_readme_layout_covers_every_package_folder():
    """Each folder of the package (and of the tests) has its line in the layout."""
    layout = set(layout_paths(README.read_text(encoding="utf-8")))
    pkg = ROOT / "src" / "passivewalk"
    folders = {f"src/passivewalk/{d.name}/" for d in pkg.iterdir()
               if d.is_dir() and (d / "__init__.py").exists()}
    folders |= {f"tests/{d.name}/" for d in (ROOT / "tests").iterdir()
                if d.is_dir() and not d.name.startswith((".", "_"))}
    assert folders <= layout, sorted(folders - layout)


def test_readme_config_example_is_a_valid_plan():
    """The study config the README prints passes the schema and the plan's checks."""
    import yaml
    from passivewalk.study.plan import load_plan
    block = re.search(r"^## Writing a study config\n.*?^```yaml\n(.*?)^```",
                      README.read_text(encoding="utf-8"), flags=re.M | re.S).group(1)
    plan = load_plan(yaml.safe_load(block))
    assert plan.grid_studies == ["steep_narrow"]
