"""STAPNet, the ablation variants, their configs and the inference wrapper."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from imipath.errors import ConfigError, QueryError
from imipath.grid.moves import MOVES
from imipath.model import (
    ARCH_NAMES,
    PolicyNet,
    STAPNet,
    STAPNetConfig,
    build_model,
    count_flops,
    count_parameters,
    named_config,
    onnx_available,
)

FOV = 11


def _random_obs(n: int, rng: np.random.Generator, fov: int = FOV) -> np.ndarray:
    obs = np.zeros((n, 4, fov, fov), dtype=np.float32)
    obs[:, 1] = rng.random((n, fov, fov)) < 0.2
    obs[:, 3] = rng.random((n, fov, fov)) * (rng.random((n, fov, fov)) < 0.2)
    rows = rng.integers(0, fov, size=(n, 2))
    cols = rng.integers(0, fov, size=(n, 2))
    obs[np.arange(n), 0, rows[:, 0], cols[:, 0]] = 1.0
    obs[np.arange(n), 2, rows[:, 1], cols[:, 1]] = 1.0
    return obs


def _goal_direction_samples(
    n: int, rng: np.random.Generator, fov: int = FOV
) -> tuple[np.ndarray, np.ndarray]:
    """Observations whose label is the move pointing from the centre towards the goal cue."""
    c = fov // 2
    obs = _random_obs(n, rng, fov)
    obs[:, 2] = 0.0
    labels = np.zeros(n, dtype=np.int64)
    for i in range(n):
        r, q = c, c
        while (r, q) == (c, c):
            r, q = (int(v) for v in rng.integers(0, fov, size=2))
        obs[i, 2, r, q] = 1.0
        obs[i, 1, c, c] = 0.0
        angle = math.atan2(-(r - c), q - c)  # y up
        score = (MOVES[:, 1] * math.cos(angle) - MOVES[:, 0] * math.sin(angle)) / np.hypot(
            MOVES[:, 0], MOVES[:, 1]
        )
        best = np.argmax(score)
        labels[i] = int(best)
    return obs, labels


@pytest.mark.parametrize("name", ["default", "paper"])
@pytest.mark.parametrize("arch", ARCH_NAMES)
@pytest.mark.parametrize("num_actions", [8, 9])
def test_output_shape_every_arch(name: str, arch: str, num_actions: int) -> None:
    model = build_model(arch, named_config(name, num_actions=num_actions))
    assert model.arch == arch
    logits = model(torch.zeros(3, 4, FOV, FOV))
    assert logits.shape == (3, num_actions)
    assert torch.isfinite(logits).all()


def test_arch_names_are_the_architectures() -> None:
    from imipath.model.stapnet.variants import ARCHITECTURES

    assert tuple(ARCHITECTURES) == ARCH_NAMES


@pytest.mark.parametrize("fov", [5, 15])
def test_other_fov(fov: int) -> None:
    for arch in ARCH_NAMES:
        model = build_model(arch, named_config("default", fov=fov))
        assert model(torch.zeros(2, 4, fov, fov)).shape == (2, 8)


def test_paper_size_matches_the_supplement() -> None:
    model = STAPNet(named_config("paper"))
    params = count_parameters(model)
    flops = count_flops(model)
    assert abs(params - 0.32e6) / 0.32e6 < 0.10, params
    assert abs(flops - 33e6) / 33e6 < 0.10, flops


def test_default_is_cpu_sized() -> None:
    model = STAPNet(named_config("default"))
    assert 30_000 <= count_parameters(model) <= 60_000
    assert count_flops(model) < 5e6
    assert count_flops(model) < count_flops(STAPNet(named_config("paper"))) / 10


def test_flop_count_grows_with_tokens() -> None:
    # Stride 1 keeps all 121 tokens instead of 36: the count must grow accordingly.
    base = count_flops(STAPNet(named_config("default")))
    dense = count_flops(STAPNet(named_config("default", token_stride=1)))
    assert dense > 3 * base


def test_positional_embedding_reaches_the_output() -> None:
    torch.manual_seed(0)
    model = STAPNet(named_config("default"))
    obs = torch.from_numpy(_random_obs(4, np.random.default_rng(1)))
    model(obs).logsumexp(dim=1).sum().backward()
    assert model.pos.grad is not None
    assert model.pos.grad.abs().sum() > 0


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("fov", 10),
        ("fov", 1),
        ("in_channels", 3),
        ("num_actions", 7),
        ("d_model", 2),
        ("heads", 5),
        ("layers", 0),
        ("conv_channels", (16, 0)),
        ("conv_channels", "16"),
        ("token_stride", 3),
        ("ffn_hidden", -1),
        ("head_pool", "max"),
        ("head_hidden", 0),
        ("dropout", 1.0),
        ("dropout", "0.1"),
    ],
)
def test_config_rejects_bad_values(field: str, value: object) -> None:
    with pytest.raises(ConfigError) as info:
        STAPNetConfig(**{field: value})  # type: ignore[arg-type]
    assert field.split("_")[0] in str(info.value)


def test_config_round_trip_and_names() -> None:
    cfg = named_config("paper", num_actions=9)
    again = STAPNetConfig.from_dict(cfg.to_dict())
    assert again == cfg
    assert again.num_actions == 9
    with pytest.raises(ConfigError, match="unknown model config"):
        named_config("huge")
    with pytest.raises(ConfigError, match="unknown STAPNetConfig field"):
        STAPNetConfig.from_dict({"width": 3})
    with pytest.raises(ConfigError, match="stapnet"):
        build_model("transformer")
    with pytest.raises(AttributeError):
        cfg.d_model = 3  # type: ignore[misc]


def _backends() -> list[str]:
    return ["torch", "jit"] + (["onnx"] if onnx_available() else [])


@pytest.mark.parametrize("backend", _backends())
def test_policy_net_probabilities(backend: str) -> None:
    torch.manual_seed(0)
    model = build_model("stapnet", named_config("default"))
    obs = _random_obs(17, np.random.default_rng(2))
    net = PolicyNet(model, backend=backend)
    phi = net.predict_proba(obs)
    assert phi.shape == (17, 8)
    assert phi.dtype == np.float32
    assert (phi >= 0).all()
    np.testing.assert_allclose(phi.sum(axis=1), 1.0, atol=1e-5)
    with torch.no_grad():
        want = torch.softmax(model(torch.from_numpy(obs)), dim=1).numpy()
    np.testing.assert_allclose(phi, want, atol=1e-5)
    np.testing.assert_allclose(net.predict_one(obs[3]), phi[3], atol=1e-5)
    assert net.predict_proba(obs[:0]).shape == (0, 8)


def test_policy_net_rejects_bad_input() -> None:
    net = PolicyNet(build_model("mlp"))
    with pytest.raises(QueryError, match=r"\(B, 4, 11, 11\)"):
        net.predict_proba(np.zeros((2, 3, 11, 11), dtype=np.float32))
    with pytest.raises(QueryError, match=r"\(4, 11, 11\)"):
        net.predict_one(np.zeros((1, 4, 11, 11), dtype=np.float32))
    with pytest.raises(ConfigError, match="backend"):
        PolicyNet(build_model("mlp"), backend="tensorrt")


def test_inference_leaves_thread_count_alone() -> None:
    before = torch.get_num_threads()
    net = PolicyNet(build_model("stapnet"), backend="jit")
    net.predict_proba(_random_obs(2, np.random.default_rng(3)))
    assert torch.get_num_threads() == before


def test_default_model_overfits_goal_direction() -> None:
    """300 structured samples (label = direction of the goal cue) are learned to >= 95 %."""
    rng = np.random.default_rng(0)
    x_np, y_np = _goal_direction_samples(300, rng)
    x, y = torch.from_numpy(x_np), torch.from_numpy(y_np)
    assert len(set(y_np.tolist())) == 8  # every move occurs
    torch.manual_seed(0)
    model = build_model("stapnet", named_config("default"))
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3, weight_decay=1e-4)
    gen = torch.Generator().manual_seed(0)
    accuracy, epochs = 0.0, 0
    while epochs < 200:
        model.train()
        for _ in range(5):
            epochs += 1
            perm = torch.randperm(300, generator=gen)
            for start in range(0, 300, 100):
                idx = perm[start : start + 100]
                loss = torch.nn.functional.cross_entropy(model(x[idx]), y[idx])
                opt.zero_grad()
                loss.backward()
                opt.step()
        model.eval()
        with torch.no_grad():
            accuracy = (model(x).argmax(dim=1) == y).float().mean().item()
        if accuracy >= 0.95:
            break
    assert accuracy >= 0.95, (accuracy, epochs)
    print(f"train accuracy {accuracy:.3f} after {epochs} epochs")
