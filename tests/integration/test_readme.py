"""Every command the README prints in a ```bash block runs as printed.

The query examples are run by tests/workflow/test_workflow.py; here the command-line
examples: each line (comments stripped) is run in a fresh directory with this
checkout's package, and must exit 0.  The long ones -- installs, the whole
study, SLURM, the benchmark -- are listed in :data:`SKIPPED` with the reason,
and the placeholder ``passivewalk <command> --help`` is run for every command.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
from conftest import ROOT


#: Printed commands not run here, and why.
SKIPPED = {
    "python -m pip install -e . && snakemake --cores 2": "installs and runs the main study (~3 min; measured by hand, README)",
    'python -m pip install -e ".[test]" && python -m pytest': "installs and runs this suite",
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
