"""Bounded loading of hostile agent zips (SPEC §9): every refusal is an AgentLoadError naming the zip and
the member, before anything large is decompressed or allocated. Each zip is crafted from a real SB3 agent."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import gymnasium as gym
import pytest
import torch
from conftest import SCENARIO
from zips import read_data, rewrite_zip

from auvbench.evaluate.loading import MAX_PARAMETERS, AgentLoadError, load_agent, read_agent_zip, recorded_spaces
from auvbench.evaluate.onnx_agent import MAX_VALUES_PER_ROW
from auvbench.evaluate.summary import agent_shapes


@pytest.fixture(scope="module")
def env() -> gym.Env:
    return gym.make(SCENARIO)


def state_of(path: Path) -> dict[str, torch.Tensor]:
    with zipfile.ZipFile(path) as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


def saved(state: dict) -> bytes:
    buffer = io.BytesIO()
    torch.save(state, buffer)
    return buffer.getvalue()


def with_state(agent_zips, tmp_path: Path, change, name: str = "sac_64x64") -> Path:
    state = state_of(agent_zips[name])
    change(state)
    return rewrite_zip(agent_zips[name], tmp_path / "hostile.zip", members={"policy.pth": saved(state)})


def refusal(path: Path, env: gym.Env) -> str:
    with pytest.raises(AgentLoadError) as caught:
        load_agent(path, env.observation_space, env.action_space)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    return message.removeprefix(f"{path}: ")


def test_a_deflated_two_gib_pickle_inside_policy_pth_is_refused_unread(agent_zips, env, tmp_path):
    """A 2 GiB ``data.pkl`` of zeros deflates to about 2 MB: the declared size is refused before inflating."""
    inner = io.BytesIO()
    archive = zipfile.ZipFile(inner, "w", zipfile.ZIP_DEFLATED, compresslevel=1)
    with archive, archive.open("archive/data.pkl", "w", force_zip64=True) as member:
        chunk = bytes(2**24)
        for _ in range(2**31 // len(chunk)):
            member.write(chunk)
    bomb = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "bomb.zip", members={"policy.pth": inner.getvalue()})
    assert bomb.stat().st_size < 10_000_000
    assert refusal(bomb, env) == (
        "member 'policy.pth': refused: member 'archive/data.pkl' is 2147483648 bytes uncompressed, limit 33554432"
    )


def test_an_oversized_member_of_the_outer_zip_is_refused(agent_zips, env, tmp_path):
    path = tmp_path / "big.zip"
    with zipfile.ZipFile(agent_zips["sac_64x64"]) as source, zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as out:
        for name in source.namelist():
            out.writestr(name, source.read(name))
        out.writestr("system_info.txt.bak", bytes(40 * 2**20))
    assert refusal(path, env) == "refused: member 'system_info.txt.bak' is 41943040 bytes uncompressed, limit 33554432"


def test_stride_zero_weights_claiming_20000_by_20000_are_refused(agent_zips, env, tmp_path):
    def bomb(state):
        state["actor.latent_pi.0.weight"] = torch.zeros(1).expand(20_000, 6)
        state["actor.latent_pi.2.weight"] = torch.zeros(1).expand(20_000, 20_000)

    path = with_state(agent_zips, tmp_path, bomb)
    assert path.stat().st_size < 1_000_000  # claims 1.6 GB of float32 weights
    assert refusal(path, env) == (
        "member 'policy.pth': refused: tensor 'actor.latent_pi.0.weight' claims shape (20000, 6) with strides "
        "(0, 0); only contiguous tensors"
    )


def test_the_parameter_cap(agent_zips, env, tmp_path):
    path = with_state(agent_zips, tmp_path, lambda s: s.update({"actor.log_std.weight": torch.zeros(MAX_PARAMETERS)}))
    text = refusal(path, env)
    assert text.startswith("member 'policy.pth': refused: tensor 'actor.log_std.weight' of shape (2000000,) brings ")
    assert text.endswith(f"limit {MAX_PARAMETERS}")


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (torch.full((64, 6), float("nan")), "tensor 'actor.latent_pi.0.weight' holds NaN or infinite values"),
        (torch.full((64, 6), float("inf")), "tensor 'actor.latent_pi.0.weight' holds NaN or infinite values"),
        (torch.zeros(64, 6, dtype=torch.complex64), "has dtype torch.complex64; only torch.float32 weights"),
        (torch.zeros(64, 6, dtype=torch.int64), "has dtype torch.int64; only torch.float32 weights"),
        (torch.zeros(64, 6, dtype=torch.float64), "has dtype torch.float64; only torch.float32 weights"),
        (torch.zeros(64, 6).to_sparse(), "has layout torch.sparse_coo; only dense (strided) tensors"),
        (torch.zeros(64, 6, device="meta"), "is on device 'meta'; only CPU tensors with data"),
    ],
)
def test_weights_must_be_finite_dense_float32(agent_zips, env, tmp_path, value, message):
    path = with_state(agent_zips, tmp_path, lambda s: s.update({"actor.latent_pi.0.weight": value}))
    text = refusal(path, env)
    assert text.startswith("member 'policy.pth': refused: tensor 'actor.latent_pi.0.weight' ")
    assert message in text


def with_data(agent_zips, tmp_path: Path, change, name: str = "sac_64x64") -> Path:
    data = read_data(agent_zips[name])
    change(data)
    return rewrite_zip(agent_zips[name], tmp_path / "hostile.zip", data=data)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda d: d["action_space"].update(low="[abc]"),
            "refused: member 'data': action_space.low '[abc]' is not a list of numbers",
        ),
        (
            lambda d: d.update(policy_kwargs={"net_arch": 64}),
            "refused: member 'data': policy_kwargs.net_arch 64 is neither a list of layer sizes nor a dict whose "
            "'pi' is one",
        ),
        (
            lambda d: d.update(policy_kwargs={"net_arch": {"qf": [64, 64]}}),
            "refused: member 'data': policy_kwargs.net_arch {'qf': [64, 64]} is neither a list of layer sizes nor "
            "a dict whose 'pi' is one",
        ),
        (
            lambda d: d["policy_class"].update(
                __module__="sb3_contrib.tqc.policies", __init__="<function TQCPolicy.__init__ at 0x7f>"
            ),
            "refused: member 'data': policy_class is sb3_contrib.tqc.policies.TQCPolicy, but the weights are a SAC "
            "policy, whose SB3 class is stable_baselines3.sac.policies.SACPolicy",
        ),
    ],
)
def test_malformed_data_fields_are_named(agent_zips, env, tmp_path, change, message):
    assert refusal(with_data(agent_zips, tmp_path, change), env) == message


FLAT = "expected 1 (the safe loader takes flat Box spaces)"


@pytest.mark.parametrize(
    ("field", "shape", "message"),
    [
        # the red team's: 14.2 GiB of export check observations, 37.3 and 9.31 GiB of Box bounds, a 924 MB peak
        ("observation_space", [1_900_000], "[1900000] holds 1900000 values, limit 65536"),
        ("action_space", [100_000, 100_000], f"[100000, 100000] has rank 2, {FLAT}"),
        ("observation_space", [100_000, 100_000], f"[100000, 100000] has rank 2, {FLAT}"),
        ("observation_space", [8000, 8000], f"[8000, 8000] has rank 2, {FLAT}"),
        ("observation_space", [MAX_VALUES_PER_ROW + 1], "[65537] holds 65537 values, limit 65536"),
        ("action_space", [MAX_VALUES_PER_ROW + 1], "[65537] holds 65537 values, limit 65536"),
        ("observation_space", [], f"[] has rank 0, {FLAT}"),
        ("observation_space", [1] * 1_000_000, f"[1, 1, 1, 1, 1, 1, ...] has rank 1000000, {FLAT}"),
        ("observation_space", ["a"], "['a']: dimension 'a' is not an int >= 1"),
        ("observation_space", [None], "[None]: dimension None is not an int >= 1"),
        ("observation_space", [True], "[True]: dimension True is not an int >= 1"),
        ("observation_space", [6.0], "[6.0]: dimension 6.0 is not an int >= 1"),
        ("action_space", [0], "[0]: dimension 0 is not an int >= 1"),
        ("action_space", [-1], "[-1]: dimension -1 is not an int >= 1"),
        ("observation_space", [10**400], "[100000000000000000...0000000000000000000] holds "
         "100000000000000000...0000000000000000000 values, limit 65536"),
    ],
)  # fmt: skip
def test_declared_space_shapes_are_refused_before_any_space_is_built(agent_zips, env, tmp_path, field, shape, message):
    """The loader (against the scenario's spaces), the exporter's spaces (``recorded_spaces``, which built Box
    bounds of the declared shape) and the summary's shapes give the same one line, naming the field, the limit and
    the value (a few items and digits of it). None of these shapes reaches numpy: the check is all in Python."""
    path = with_data(agent_zips, tmp_path, lambda d: d[field].update(_shape=shape))
    expected = f"refused: member 'data': {field}._shape {message}"
    assert refusal(path, env) == expected
    data, _ = read_agent_zip(path)
    for read in (lambda: recorded_spaces(data, path), lambda: agent_shapes(path)):
        with pytest.raises(AgentLoadError) as caught:
            read()
        assert str(caught.value) == f"{path}: {expected}"


def test_the_evaluators_summary_names_the_zip_and_the_field(agent_zips, tmp_path, capsys):
    from auvbench.evaluate.__main__ import main

    path = with_data(agent_zips, tmp_path, lambda d: d["observation_space"].update(_shape=["a"]))
    assert main([str(path), "--no-progress"]) == 1  # no --scenario: the shapes pick the scenarios
    assert capsys.readouterr().err.splitlines() == [
        f"auvbench.evaluate: error: {path}: refused: member 'data': observation_space._shape ['a']: dimension 'a' "
        "is not an int >= 1"
    ]


def test_the_widest_declared_shapes_are_accepted(agent_zips, tmp_path):
    data = read_data(agent_zips["sac_64x64"])
    data["observation_space"]["_shape"] = [MAX_VALUES_PER_ROW]
    data["action_space"].update(_shape=[MAX_VALUES_PER_ROW], low="[-1.]", high="[1.]")
    observation_space, action_space = recorded_spaces(data, tmp_path / "wide.zip")
    assert observation_space.shape == action_space.shape == (MAX_VALUES_PER_ROW,)
    assert agent_shapes(agent_zips["sac_64x64"]) == ((6,), (1,))


def test_deeply_nested_data_json_is_refused(agent_zips, env, tmp_path):
    deep = ("[" * 100_000 + "]" * 100_000).encode()
    data = json.dumps(read_data(agent_zips["sac_64x64"]))[:-1] + ', "deep": ' + deep.decode() + "}"
    path = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "deep.zip", members={"data": data.encode()})
    assert refusal(path, env) == "refused: member 'data' is JSON nested too deeply"


def test_a_bad_crc_names_the_member(agent_zips, env, tmp_path):
    raw = bytearray(agent_zips["sac_64x64"].read_bytes())
    with zipfile.ZipFile(agent_zips["sac_64x64"]) as archive:
        info = archive.getinfo("data")
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    raw[start + 10] ^= 0xFF  # one byte of the stored JSON flipped: its CRC no longer matches
    path = tmp_path / "crc.zip"
    path.write_bytes(bytes(raw))
    assert refusal(path, env).startswith("refused: member 'data' cannot be read: BadZipFile: Bad CRC-32")


def test_the_reference_agents_still_load(env):
    root = Path(__file__).resolve().parents[2] / "leaderboard/reference/runs/SingleObstacle-v0"
    for path in sorted(root.glob("*/seed0/agent.zip")):
        load_agent(path, env.observation_space, env.action_space)
