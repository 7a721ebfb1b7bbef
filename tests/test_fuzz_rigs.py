"""Fuzzing rig files and the calibration's point files (issue 26). The shipped example rigs are
mutated as documents and as bytes and read by ``hidex-calibrate perturb`` (load, write a copy,
load it back) in-process; measured-point and session CSVs by ``hidex-calibrate verify``; in the slow
suite ``hidex-run --rig`` too. The contract: exit 0, 1 or 2, never a traceback, nothing written on
exit 2. And the contradictions: a rig is accepted exactly when its grip, stream and module ids agree."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzing import COUNT_ONLY, DATA, FAST, SLOW, Outcomes, check_contract, dump_yaml, mutated, mutated_bytes
from hidex.cli import calibrate as calibrate_cli
from hidex.cli import run as run_cli
from hidex.hardware.config import RigError, load_rig

RIGS = Path(__file__).resolve().parents[1] / "calibration" / "rigs"
DOCS = {kind: yaml.safe_load((RIGS / f"{kind}.yaml").read_text()) for kind in ("ddhand", "delta_array")}


@pytest.fixture(scope="module")
def outcomes():
    tally: dict[str, Outcomes] = {}
    yield lambda kind: tally.setdefault(kind, Outcomes(kind))
    for o in tally.values():
        o.save()


def perturb(outcomes, folder: Path, data: bytes, what: str) -> int:
    rig, out = folder / "rig.yaml", folder / "out.yaml"
    rig.write_bytes(data)
    out.unlink(missing_ok=True)
    code = check_contract(outcomes("rig YAML"), calibrate_cli.main, ["perturb", "--rig", rig, "--out", out],
                          {0, 2}, [rig.name], what)
    if code == 2 and not COUNT_ONLY:
        assert not out.exists(), f"{what}: refused, yet {out.name} was written"
    return code


def document_cases(budget, kind: str):
    @budget
    @given(case=mutated(DOCS[kind]))
    def case(tmp_path, outcomes, case):
        doc, what = case
        perturb(outcomes, tmp_path, dump_yaml(doc).encode(), what)

    return case


def bytes_cases(budget):
    @budget
    @given(kind=st.sampled_from(sorted(DOCS)), data=st.data())
    def case(tmp_path, outcomes, kind, data):
        corrupt, what = data.draw(mutated_bytes((RIGS / f"{kind}.yaml").read_bytes()))
        perturb(outcomes, tmp_path, corrupt, what)

    return case


def points_cases(budget):
    session = (DATA / "calibration" / "session.csv").read_bytes()
    measured = (DATA / "calibration" / "measured.csv").read_bytes()

    @budget
    @given(which=st.sampled_from(["session", "measured"]), data=st.data())
    def case(tmp_path, outcomes, which, data):
        files = {"session": session, "measured": measured}
        files[which], what = data.draw(mutated_bytes(files[which]))
        for name, content in files.items():
            (tmp_path / f"{name}.csv").write_bytes(content)
        check_contract(outcomes("calibration points CSV"), calibrate_cli.main,
                       ["verify", "--rig", RIGS / "ddhand.yaml", "--session", tmp_path / "session.csv",
                        "--measured", tmp_path / "measured.csv"], {0, 1, 2}, [f"{which}.csv"], what)

    return case


test_fuzz_ddhand_rig = document_cases(FAST, "ddhand")
test_fuzz_delta_rig = document_cases(FAST, "delta_array")
test_fuzz_rig_bytes = bytes_cases(FAST)
test_fuzz_calibration_points = points_cases(FAST)
test_fuzz_ddhand_rig_long = pytest.mark.slow(document_cases(SLOW, "ddhand"))
test_fuzz_delta_rig_long = pytest.mark.slow(document_cases(SLOW, "delta_array"))
test_fuzz_rig_bytes_long = pytest.mark.slow(bytes_cases(SLOW))
test_fuzz_calibration_points_long = pytest.mark.slow(points_cases(SLOW))


def test_the_unmutated_rigs_and_points_are_accepted(tmp_path, outcomes):
    for kind in DOCS:
        assert perturb(outcomes, tmp_path, (RIGS / f"{kind}.yaml").read_bytes(), "unmutated") == 0
    shutil.copy(DATA / "calibration" / "session.csv", tmp_path / "session.csv")
    assert check_contract(outcomes("baseline"), calibrate_cli.main,
                          ["verify", "--rig", RIGS / "ddhand.yaml", "--session", tmp_path / "session.csv",
                           "--measured", DATA / "calibration" / "measured.csv"], {0}, [], "unmutated") == 0


# ---- contradictions: accepted exactly when consistent ---------------------------------------------

whole = st.integers(min_value=-5, max_value=70_000)


@FAST
@given(min_force=st.floats(-1, 5), max_force=st.floats(-1, 5), lead=whole, capacity=whole)
def test_a_ddhand_rig_is_accepted_exactly_when_its_grip_and_stream_agree(tmp_path, min_force, max_force, lead,
                                                                         capacity):
    path = tmp_path / "rig.yaml"
    path.write_text(f"robot: ddhand\ncan: {{}}\ngrip: {{min_force: {min_force!r}, max_force: {max_force!r}}}\n"
                    f"stream: {{stream_lead: {lead}, queue_capacity: {capacity}}}\n")
    consistent = (0 <= min_force <= max_force and max_force > 0 and 1 <= lead <= capacity <= 0xFFFF)
    try:
        config = load_rig(path)
    except RigError:
        assert not consistent
    else:
        assert consistent, (min_force, max_force, lead, capacity)
        assert config.stream.stream_lead <= config.stream.queue_capacity <= 0xFFFF


@FAST
@given(ids=st.lists(st.integers(-2, 300), min_size=1, max_size=6), lead=st.integers(-1, 300),
       capacity=st.integers(-1, 300))
def test_a_delta_rig_is_accepted_exactly_when_its_modules_and_chunks_agree(tmp_path, ids, lead, capacity):
    path = tmp_path / "rig.yaml"
    path.write_text(f"robot: delta_array\nserial: {{port: /dev/ttyUSB0}}\n"
                    f"stream: {{module_ids: {ids}, stream_lead_chunks: {lead}, chunk_capacity: {capacity}}}\n")
    consistent = (all(1 <= i <= 254 for i in ids) and len(set(ids)) == len(ids)
                  and 1 <= lead < capacity <= 255)
    try:
        load_rig(path)
    except RigError:
        assert not consistent
    else:
        assert consistent, (ids, lead, capacity)


@pytest.fixture(scope="module")
def ddhand_plan_file(tmp_path_factory) -> Path:
    from test_hw_support import ddhand_plan

    path = tmp_path_factory.mktemp("plan") / "plan.json"
    ddhand_plan()[2].write(path)
    return path


@pytest.mark.slow
@settings(SLOW, max_examples=30)
@given(case=mutated(DOCS["ddhand"]))
def test_fuzz_hidex_run_rig(tmp_path_factory, ddhand_plan_file, outcomes, case):
    """hidex-run --rig with a mutated DDHand rig (simulated): it runs, faults, or refuses with no log."""
    doc, what = case
    folder = tmp_path_factory.mktemp("run")
    rig, log = folder / "rig.yaml", folder / "run.mcap"
    rig.write_text(dump_yaml(doc))
    code = check_contract(outcomes("rig YAML (hidex-run)"), run_cli.main,
                          ["--robot", "ddhand", "--plan", ddhand_plan_file, "--rig", rig, "--no-physics", "--json",
                           "--log", log], {0, 1, 2}, [rig.name, "rig"], what)
    if code == 2:
        assert not log.exists(), f"{what}: refused, yet a log was written"
