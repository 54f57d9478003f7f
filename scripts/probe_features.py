#!/usr/bin/python3
"""Can the preimage head learn on a checkpoint's image features when they stop changing, and how
much do the features change between two checkpoints? (docs/decisions.md T-13)

usage:
  PYTHONPATH=build/python /usr/bin/python3 scripts/probe_features.py drift A.pt B.pt DATA.h5
      relative change |f_B - f_A| / |f_B| of the image encoders' outputs on the first 3000 crops
  PYTHONPATH=build/python /usr/bin/python3 scripts/probe_features.py head CKPT TRAIN.h5 VAL.h5 \
      [EPISODES 1500] [STEPS 3000]
      a fresh preimage head (the model's sizes, PyTorch default init, Adam 1e-3, batch 128,
      i.i.d. (step, non-leaf level) samples) trained on CKPT's frozen encoder features of the
      first EPISODES training episodes; prints the validation exact-preimage rate (every cell
      right, 2048 random validation samples) and the dead first-layer units as it trains.

Deterministic (seeds 0 and 1), one thread. Reads only the first episodes of each file.
"""
import sys
import time

import h5py
import numpy as np
import torch
from torch.nn import functional as F

import rpn.torch as rt


def encode(model, path, episodes):
    f = h5py.File(path, "r")
    so = f["episodes/step_offset"][: episodes + 1]
    ns = so[-1]
    lo = f["steps/level_offset"][: ns + 1]
    nl = lo[-1]
    ci = f["steps/crop_index"][:ns]
    c0, c1 = ci.min(), ci.max() + 1
    px = f["crops/pixels"][c0:c1]
    out = []
    with torch.no_grad():
        for i in range(0, len(px), 2048):
            x = torch.from_numpy(px[i:i + 2048]).permute(0, 3, 1, 2).float() / 255.0
            out.append(model.encoder(x))
    pairs = np.array([(s, l) for s in range(ns) for l in range(lo[s], lo[s + 1] - 1)])
    return dict(feats=torch.cat(out), ci=(ci - c0).astype(np.int64), g=f["levels/goal"][:nl],
                m=f["levels/goal_mask"][:nl], fo=f["levels/focus"][:nl], pairs=pairs)


def batch(d, idx, n):
    s, l = d["pairs"][idx, 0], d["pairs"][idx, 1]
    x = d["feats"][torch.from_numpy(d["ci"][s].reshape(-1))].view(len(idx), n, -1)
    cls = np.where(d["fo"][l] > 0, d["g"][l], 2).astype(np.int64)
    tgt = np.where(d["m"][l + 1] > 0, d["g"][l + 1], 2).astype(np.int64)
    return x, F.one_hot(torch.from_numpy(cls), 3).float(), torch.from_numpy(tgt)


def head(ckpt, train, val, episodes=1500, steps=3000):
    model = rt.load(ckpt)
    if not hasattr(model, "preimage"):
        sys.exit(f"{ckpt}: a {model.config['kind']} model has no preimage head")
    n = model.config["num_objects"]
    t0 = time.time()
    tr, va = encode(model, train, episodes), encode(model, val, max(1, episodes // 5))
    print(f"encoded {len(tr['feats'])} + {len(va['feats'])} crops in {time.time() - t0:.0f} s; "
          f"{len(tr['pairs'])} training samples", flush=True)
    torch.manual_seed(0)
    cells = tr["g"].shape[1] * tr["g"].shape[2]
    fresh = rt.GoalHead(n * tr["feats"].shape[1], cells, model.config["hidden"])
    opt = torch.optim.Adam(fresh.parameters(), lr=1e-3)
    rng = np.random.default_rng(0)
    vidx = np.random.default_rng(1).choice(len(va["pairs"]), min(2048, len(va["pairs"])),
                                           replace=False)
    vb = [batch(va, vidx[i:i + 256], n) for i in range(0, len(vidx), 256)]
    for step in range(1, steps + 1):
        x, g, t = batch(tr, rng.integers(0, len(tr["pairs"]), 128), n)
        loss = F.cross_entropy(fresh(x, g).reshape(-1, 3), t.reshape(-1))
        opt.zero_grad()
        loss.backward()
        opt.step()
        if step in (10, 100) or step % 500 == 0:
            ok, alive = 0, None
            with torch.no_grad():
                for x, g, t in vb:
                    ok += (fresh(x, g).argmax(-1) == t).all(-1).all(-1).sum().item()
                    inp = torch.cat([x.reshape(len(x), -1), g.reshape(len(x), -1)], 1)
                    a = (fresh.mlp[0](inp) > 0).any(0)
                    alive = a if alive is None else alive | a
            print(f"step {step}: train loss {loss.item():.5f}, validation exact preimage "
                  f"{100.0 * ok / len(vidx):.1f} %, dead first-layer units "
                  f"{int((~alive).sum())} of {alive.numel()}", flush=True)


def drift(a, b, data):
    px = torch.from_numpy(h5py.File(data, "r")["crops/pixels"][:3000]).permute(0, 3, 1, 2)
    px = px.float() / 255.0
    with torch.no_grad():
        fa, fb = rt.load(a).encoder(px), rt.load(b).encoder(px)
    print(f"relative change {((fa - fb).norm() / fb.norm()).item():.3f}; features alive "
          f"{int((fa.max(0).values > 0).sum())} -> {int((fb.max(0).values > 0).sum())} of "
          f"{fb.shape[1]}; max {fa.max().item():.1f} -> {fb.max().item():.1f}")


def main():
    torch.set_num_threads(1)
    args = sys.argv[1:]
    if len(args) == 4 and args[0] == "drift":
        drift(*args[1:])
    elif 4 <= len(args) <= 6 and args[0] == "head":
        head(args[1], args[2], args[3], *(int(a) for a in args[4:]))
    else:
        sys.exit(__doc__.strip().splitlines()[3])


if __name__ == "__main__":
    main()
