#!/usr/bin/python3
"""Loads an rpn checkpoint with Debian's python3-torch (weights_only=True), rebuilds the grid RPN's MLPs in plain
torch from the state dict, and checks their outputs on the fixed inputs saved by the C++ test
against the C++ model's outputs, and that the checksum the C++ writer stored is the one
python/rpn/torch.py computes (loaded from the source tree: no build needed).
Usage: check_checkpoint.py CHECKPOINT CASE. Exit 0 on success."""
import importlib.util
import json
import pathlib
import sys

import torch


def rpn_torch():
    path = pathlib.Path(__file__).resolve().parents[2] / "python" / "rpn" / "torch.py"
    spec = importlib.util.spec_from_file_location("rpn_torch_source", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def mlp(sd, prefix):
    layers = []
    i = 0
    while f"{prefix}.{i}.weight" in sd:
        w = sd[f"{prefix}.{i}.weight"]
        lin = torch.nn.Linear(w.shape[1], w.shape[0])
        lin.weight.data.copy_(w)
        lin.bias.data.copy_(sd[f"{prefix}.{i}.bias"])
        layers += [lin, torch.nn.ReLU()]
        i += 1
    return torch.nn.Sequential(*layers[:-1])  # no output activation


def main():
    ckpt = torch.load(sys.argv[1], weights_only=True)  # PyTorch >= 2.6's default
    case = torch.load(sys.argv[2])
    assert ckpt["format"] == "rpn-checkpoint" and ckpt["version"] == 2
    meta = json.loads(ckpt["metadata"])
    assert meta["model"]["kind"] == "rpn", meta["model"]["kind"]
    sd = ckpt["state_dict"]
    states, focus = case["states"], case["focus"]
    b = states.shape[0]
    x = torch.cat([states.reshape(b, -1), focus.reshape(b, -1)], 1)
    with torch.no_grad():
        got = {
            "preimage": mlp(sd, "preimage.mlp")(x).view(focus.shape),
            "reachable": mlp(sd, "reachable.mlp")(x),
        }
        ent = states[torch.arange(b), case["sat_entity"]]
        got["satisfied"] = mlp(sd, "satisfied.mlp")(torch.cat([ent, case["sat_symbols"]], 1))
        src = states[torch.arange(b), case["dep_src"]]
        tgt = states[torch.arange(b), case["dep_tgt"]]
        got["dependency"] = mlp(sd, "dependency.mlp")(torch.cat([src, tgt, case["dep_symbols"]], 1))
    worst = 0.0
    for k, v in got.items():
        diff = (v - case[k]).abs().max().item()
        worst = max(worst, diff)
        if diff > 1e-5:
            print(f"{k}: max abs diff {diff}")
            return 1
    if "optimizer" in ckpt:
        assert ckpt["optimizer"]["step"] >= 0
    want = rpn_torch().content_checksum(ckpt["metadata"], sd, ckpt.get("optimizer"))
    if ckpt["checksum"] != want:
        print(f"checksum: stored {ckpt['checksum']}, computed {want}")
        return 1
    print(f"ok: {len(sd)} tensors, max abs diff {worst:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
