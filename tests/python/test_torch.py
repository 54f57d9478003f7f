"""rpn.torch: nn.Modules whose state_dict keys are our checkpoints', weights_only loading, head
by head parity with the C++ networks (libtorch, through rpn.load_predictor) to 1e-5, and a
Python fine-tune that the C++ planner loads."""

import numpy as np
import pytest
import torch

import rpn
import rpn.torch as rt
from conftest import run_rpn

TOL = 1e-5


def batch_inputs(domain, obs, seed=0, k=4):
    """A batch of observations with random goal classes and K random atoms per sample."""
    g = np.random.default_rng(seed)
    b = len(obs)
    e, p = domain.num_entities, domain.num_predicates
    classes = g.integers(0, 3, size=(b, e, p)).astype(np.uint8)
    atoms = [[(int(g.integers(e)), int(g.integers(p)), bool(g.integers(2))) for _ in range(k)]
             for _ in range(b)]
    return classes, atoms


def python_outputs(model, obs, classes, atoms):
    """Every head of `model` on the whole batch at once."""
    p = model.num_predicates
    states = rt.states_from_observations(obs)
    out = {}
    with torch.no_grad():
        f = model.encode(states)
        oh = rt.goal_one_hot(classes)
        if "preimage" in model.heads:
            out["preimage"] = model.preimage_logits(f, oh).numpy()
            out["reachable"] = model.reachable_logits(f, oh).numpy()
        if "subgoal" in model.heads:
            out["subgoal"] = model.subgoal_logits(f, oh).numpy()
        if "focus" in model.heads:
            out["focus"] = model.focus_logits(f, oh).numpy()
        if "satisfied" in model.heads:
            rows = [(b, a) for b, sample in enumerate(atoms) for a in sample]
            idx = torch.tensor([b for b, _ in rows])
            fr = rt.Features(f.objects[idx], f.entities[idx])
            ent = torch.tensor([a[0] for _, a in rows])
            sym = rt.atom_symbols([a[2] for _, a in rows], [a[1] for _, a in rows], p)
            out["satisfied"] = model.satisfied_logits(fr, ent, sym).numpy().reshape(
                len(atoms), -1, 2)
            pairs = [(b, s[r], s[c]) for b, s in enumerate(atoms) for r in range(len(s))
                     for c in range(len(s)) if r != c]
            idx = torch.tensor([b for b, _, _ in pairs])
            fr = rt.Features(f.objects[idx], f.entities[idx])
            src = torch.tensor([x[0] for _, x, _ in pairs])
            tgt = torch.tensor([y[0] for _, _, y in pairs])
            sym = torch.cat([rt.atom_symbols([x[2] for _, x, _ in pairs],
                                             [x[1] for _, x, _ in pairs], p),
                             rt.atom_symbols([y[2] for _, _, y in pairs],
                                             [y[1] for _, _, y in pairs], p)], 1)
            out["dependency"] = model.dependency_logits(fr, src, tgt, sym).numpy().reshape(
                len(atoms), -1, 2)
    return out


def cpp_outputs(path, obs, classes, atoms):
    """The same heads through the C++ networks, sample by sample (batch 1)."""
    pred = rpn.load_predictor(path)
    kind = pred.config["kind"]
    out = {}
    for b in range(len(obs)):
        pred.set_state(obs[b])
        rows = {}
        if kind in ("rpn", "rp-only"):
            rows["preimage"], rows["reachable"] = pred.preimage_reachable(classes[b])
        if kind in ("ss-only", "e2e"):
            rows["subgoal"] = pred.subgoal(classes[b])
        if kind == "rp-only":
            rows["focus"] = pred.focus(classes[b])
        if kind in ("rpn", "ss-only"):
            rows["satisfied"] = pred.satisfied(atoms[b])
            rows["dependency"] = pred.dependency(atoms[b])
        for k, v in rows.items():
            out.setdefault(k, []).append(v)
    return {k: np.stack(v) for k, v in out.items()}


def assert_parity(path, obs, domain):
    model = rt.load(path)
    classes, atoms = batch_inputs(domain, obs)
    py = python_outputs(model, obs, classes, atoms)
    cpp = cpp_outputs(path, obs, classes, atoms)
    assert set(py) == set(cpp) and py
    worst = {k: float(np.abs(py[k] - cpp[k]).max()) for k in py}
    assert all(w <= TOL for w in worst.values()), worst
    return worst


def grid_observations(data, n=6):
    ds = rpn.read_dataset(data)
    return np.ascontiguousarray(ds.arrays["steps/observation"][:: max(1, ds.num_steps // n)][:n])


@pytest.mark.parametrize("kind", ["rpn", "ss-only", "rp-only", "e2e"])
def test_grid_heads_match_cpp(kind, grid_checkpoints, grid_data):
    path = grid_checkpoints[kind]
    model = rt.load(path)
    assert isinstance(model, {"rpn": rt.RPN, "ss-only": rt.SSOnly, "rp-only": rt.RPOnly,
                              "e2e": rt.E2E}[kind])
    assert_parity(path, grid_observations(grid_data[0]), rpn.domain("doorkey"))


def test_kitchen_heads_match_cpp(kitchen_checkpoint):
    env = rpn.make("kitchen-i1-d1", teleport=True)
    obs = np.stack([env.reset(seed=s)[0] for s in range(2)])
    assert_parity(kitchen_checkpoint, obs, env.domain)


def test_every_checkpoint_loads_with_weights_only(grid_checkpoints):
    run = grid_checkpoints["rpn"].parent
    files = sorted(run.glob("*.pt"))
    assert any("epoch_" in f.name for f in files)  # resume files carry the optimizer state
    for f in files:
        root = torch.load(f, weights_only=True)
        assert root["format"] == "rpn-checkpoint" and root["version"] == 2
        assert all(isinstance(v, torch.Tensor) for v in root["state_dict"].values())
        if "optimizer" in root:
            assert set(root["optimizer"]) == {"step", "exp_avg", "exp_avg_sq"}
    model = rt.load(run / "best.pt")
    assert set(model.state_dict()) == set(torch.load(run / "best.pt",
                                                     weights_only=True)["state_dict"])
    assert rpn.data.checkpoint_metadata(run / "best.pt")["model"]["kind"] == "rpn"


def test_python_fine_tune_round_trips_to_the_cpp_planner(grid_checkpoints, grid_data, workdir):
    src = grid_checkpoints["rpn"]
    model = rt.load(src)
    before = {k: v.clone() for k, v in model.state_dict().items()}
    ds = rpn.read_dataset(grid_data[0])
    a = ds.arrays
    steps = np.arange(0, ds.num_steps, 3)
    leaf = a["steps/level_offset"][steps + 1] - 1  # each step's leaf level (reachable = 1)
    states = rt.states_from_observations(a["steps/observation"][steps])
    focus_classes = np.where(a["levels/focus"][leaf] == 1, a["levels/goal"][leaf], 2)
    focus = rt.goal_one_hot(focus_classes)
    target = torch.as_tensor(a["levels/reachable"][leaf]).long()
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    model.train()
    for _ in range(5):
        opt.zero_grad()
        f = model.encode(states)
        loss = torch.nn.functional.cross_entropy(model.reachable_logits(f, focus), target)
        loss.backward()
        opt.step()
    model.eval()
    assert any(not torch.equal(before[k], v) for k, v in model.state_dict().items())
    out = workdir / "finetuned.pt"
    rt.save(model, out)
    torch.load(out, weights_only=True)
    # The C++ networks load it and give the Python outputs; the C++ planner runs it.
    assert_parity(out, grid_observations(grid_data[0]), rpn.domain("doorkey"))
    assert rt.load(out).metadata["extra"]["saved_by"] == "rpn.torch"
    env = rpn.make("doorkey-d2")
    env.reset(seed=0)
    assert rpn.load_planner(out).plan(env)["trace"]
    r = run_rpn("eval", "--task", "doorkey-d2", "--model", out, "--trials", 3, "--seeds", 1)
    assert "success" in r.stdout.lower()


def test_load_verifies_the_checksum_and_finite_values(grid_checkpoints, workdir):
    """rpn.torch.load refuses what the C++ loader refuses (docs/decisions.md RL-3): a flipped bit
    or a zeroed 4 kB block in the weights (checksum mismatch), NaN weights; a version-1 file
    (no checksum) loads with a warning."""
    good = grid_checkpoints["rpn"].read_bytes()
    mid = len(good) // 2 // 4096 * 4096
    flipped = bytearray(good)
    flipped[mid + 100] ^= 0x20
    zeroed = bytearray(good)
    zeroed[mid:mid + 4096] = bytes(4096)
    for name, data in (("flipped.pt", flipped), ("zeroed.pt", zeroed)):
        path = workdir / name
        path.write_bytes(bytes(data))
        with pytest.raises(ValueError, match="corrupt"):
            rt.load(path)
    root = torch.load(grid_checkpoints["rpn"], weights_only=True)
    name = sorted(root["state_dict"])[0]
    root["state_dict"][name] = torch.full_like(root["state_dict"][name], float("nan"))
    root["checksum"] = rt.content_checksum(root["metadata"], root["state_dict"],
                                           root.get("optimizer"))
    torch.save(root, workdir / "nan.pt")
    with pytest.raises(ValueError, match="NaN"):
        rt.load(workdir / "nan.pt")
    old = torch.load(grid_checkpoints["rpn"], weights_only=True)
    old["version"] = 1
    del old["checksum"]
    torch.save(old, workdir / "v1.pt")
    assert rt.load(workdir / "v1.pt").metadata["model"]["kind"] == "rpn"
