"""Datasets through the C++ reader, checked against h5py reading the same file."""

import h5py
import numpy as np

import rpn


def test_reader_arrays_equal_the_hdf5_file(grid_data):
    data, _ = grid_data
    ds = rpn.read_dataset(data)
    assert ds.info["task"] == "doorkey-d2" and ds.num_episodes == 20
    with h5py.File(data, "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for name in names:
            key = name
            if key not in ds.arrays:
                continue
            got = ds.arrays[key]
            want = f[name][()]
            assert np.array_equal(got.reshape(want.shape), want), name
        assert ds.info["num_entities"] == int(f.attrs["E"])
    assert not ds.arrays["steps/observation"].flags["WRITEABLE"]


def test_episodes_iterate_with_labels(grid_data):
    data, _ = grid_data
    ds = rpn.read_dataset(data)
    eps = list(ds)
    assert len(eps) == ds.num_episodes
    assert sum(len(ep["steps"]["action"]) for ep in eps) == ds.num_steps
    ep = eps[0]
    assert isinstance(ep["goal"], rpn.Goal) and len(ep["goal"]) == len(ep["goal_atoms"])
    assert ep["steps"]["action"][-1] == ds.info["done_action"]
    lab = ep["labels"][0]
    assert lab["goal"].shape[1:] == (ds.info["num_entities"], ds.info["num_predicates"])
    assert lab["satisfied"].shape[1] == 3 + 2 * ds.info["num_predicates"]


def test_reader_errors_name_the_file(workdir):
    bad = workdir / "bad.h5"
    bad.write_bytes(b"not hdf5")
    try:
        rpn.read_dataset(bad)
    except rpn.Error as e:
        assert str(bad) in str(e)
    else:
        raise AssertionError("no error")
