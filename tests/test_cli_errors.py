"""Every command refuses bad input the same way: one `smaclite-train[ SUBCOMMAND]: error: ...` line on
stderr that says what is wrong, exit status 2, and nothing written."""
from __future__ import annotations

import pytest

from smaclite_dsr.cli import main

CASES = [  # argv ({t}: a folder that must stay unwritten), the start of the error line
    ("nosuch qmix", "smaclite-train: error: unknown scenario 'nosuch'"),
    ("lbf-8x8-2p-2f-coop qmix --set lr_typo=1 --out {t}", "smaclite-train: error: "),
    ("report {t}/nowhere", "smaclite-train report: error: {t}/nowhere: no such folder"),
    ("replay lbf-8x8-2p-2f-coop --out {t}/r.gif",
     "smaclite-train replay: error: replay draws combat maps; lbf-8x8-2p-2f-coop is a lbf scenario"),
    ("replay 3m --out {t}/r.txt", "smaclite-train replay: error: "),
    ("replay nosuch --out {t}/r.gif", "smaclite-train replay: error: unknown scenario 'nosuch'"),
    ("compare 3m --methods ; --t-max 100 --out {t}", "smaclite-train compare: error: --methods ' ': give at least one"),
    ("compare 3m --methods qmix --t-max 0 --out {t}", "smaclite-train compare: error: argument --t-max: expected"),
    ("sweep experiments/cpu-dilemma.yaml --seeds 0 --out {t}",
     "smaclite-train sweep: error: argument --seeds: expected"),
    ("sweep {t}/none.yaml --out {t}", "smaclite-train sweep: error: "),
    ("eval {t}/norun", "smaclite-train eval: error: "),
]


@pytest.mark.parametrize("argv, start", CASES, ids=[c[0].split(" {")[0].split(" --out")[0] for c in CASES])
def test_a_refusal_is_one_error_line_and_status_2(tmp_path, capsys, argv, start):
    t = tmp_path / "t"
    assert main([" " if a == ";" else a.format(t=t) for a in argv.split()]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(start.format(t=t)), err
    assert len(lines[0]) > len(start.format(t=t).split(": error: ")[0]) + 20  # it says what is wrong
    assert not t.exists()
