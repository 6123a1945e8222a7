"""benchmarks/reference/reference.py without the reference venv: the key mapping it prints, and the
runs it refuses in one line before anything starts (the learning comparison itself: test_reference.py)."""
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "reference" / "reference.py"


def keys(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), "keys", *args], capture_output=True, text=True, timeout=120)


def test_keys_prints_every_matched_and_unmatched_key():
    out = keys("lbf-8x8-2p-2f-coop", "qmix", "--set", "env_args.avail_actions=all", "--set", "timeout_as_terminal=true")
    assert out.returncode == 0, out.stderr
    assert "lr                           -> lr = 0.0003" in out.stdout  # trainers/qmix.yaml's LBF column
    assert "epsilon_anneal_time          -> epsilon_anneal_time = 200000" in out.stdout
    matched, unmatched = out.stdout.split("not matched (ours = value: why):")
    assert "scenario                     -> env_args.key = 'lbforaging:Foraging-8x8-2p-2f-coop-v3'" in matched
    assert "timeout_as_terminal          -> (gymma: a timeout is a terminal) = True" in matched
    assert "skip_padding                 = True: ours only" in unmatched and "timeout_as_terminal" not in unmatched


def test_a_run_the_reference_cannot_make_is_refused_in_one_line():
    for args, says in ((("3m", "qmix"), "3m is a combat scenario: pymarlzooplus's gymma runs lbforaging"),
                       (("lbf-8x8-2p-2f-coop", "qmix"), "run ours with env_args.avail_actions=all"),
                       (("lbf-8x8-2p-2f-coop", "qmix", "--set", "sight.mode=dsr"), "field 'sight'"),
                       (("nosuch", "qmix"), "unknown scenario 'nosuch'; known scenarios: 10m_vs_11m, 3m")):
        out = keys(*args)
        assert out.returncode == 1 and "Traceback" not in out.stderr, out.stderr
        assert out.stderr.startswith("reference.py keys: ") and says in out.stderr and out.stderr.count("\n") == 1


def test_a_record_is_finished_when_sacred_says_the_run_completed(tmp_path):
    import importlib.util
    import json

    spec = importlib.util.spec_from_file_location("reference_harness", SCRIPT)
    reference = sys.modules["reference_harness"] = importlib.util.module_from_spec(spec)  # its dataclasses need it
    spec.loader.exec_module(reference)
    from smaclite_dsr.train.config import parse_set, resolve_config
    from smaclite_dsr.train.loop import resolve_sight

    sets = parse_set(["env_args.avail_actions=all", "timeout_as_terminal=true"])
    cfg = resolve_sight(resolve_config("lbf-8x8-2p-2f-coop", "qmix", sets, flags={"t_max": 1000}))
    sacred = tmp_path / "reference" / "results" / "sacred" / "qmix" / "key" / "1"
    sacred.mkdir(parents=True)
    # EPyMARL tests when a whole interval has passed: its last test point comes before t_max
    (sacred / "info.json").write_text(json.dumps({
        "test_return_mean_T": [0, 500], "test_return_mean": [0.0, {"py/object": "numpy.float64", "value": 0.25}],
        "test_return_std": [0.0, 0.1], "test_ep_length_mean": [50.0, 50.0], "return_mean_T": [0, 490],
        "return_mean": [0.0, 0.2]}))
    run = tmp_path / "run"
    for status, done in (("RUNNING", False), ("COMPLETED", True)):
        (sacred / "run.json").write_text(json.dumps({"status": status}))
        reference.record_from_sacred(sacred / "info.json", run, cfg, reference.map_config(cfg))
        assert (run / "done.json").is_file() == done
    lines = [json.loads(x) for x in (run / "metrics.jsonl").read_text().splitlines()]
    assert lines[-1] == {"step": 500, "test/return_mean": 0.25, "test/return_std": 0.1, "test/ep_length_mean": 50.0,
                         "train/return_mean": 0.2}
