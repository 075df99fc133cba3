"""trajectory.h5 (`uavsim run --trajectory hdf5`): readable with h5py, units as attributes, and
the two lines the README gives load it into a DataFrame whose values equal trajectory.csv's."""
import csv

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")
pd = pytest.importorskip("pandas")


def load_h5(path):
    # the README's two lines
    f = h5py.File(path); t = f["trajectory"]
    df = pd.DataFrame({k: t[k][:] for k in t}).assign(uav=lambda d: f["uav_ids"].asstr()[:][d.uav_index])
    return f, df


def test_hdf5_values_equal_the_csv(sim_run):
    csv_dir = sim_run("paper_fig7.json", "--duration", "20")
    h5_dir = sim_run("paper_fig7.json", "--duration", "20", "--trajectory", "hdf5")
    f, h5 = load_h5(f"{h5_dir}/trajectory.h5")
    assert f.attrs["format"] == "uavsim-trajectory/1"
    assert int(f.attrs["record_every"]) == 1
    assert f["trajectory/x_m"].attrs["units"] == "m"
    assert f["trajectory/yaw_rate_rps"].attrs["units"] == "rad/s"
    assert f["trajectory/t_s"].compression == "gzip"
    phase_names = list(f.attrs["phase_names"])
    # round_trip: pandas' default float parser may be an ulp off the shortest round-trip text
    c = pd.read_csv(f"{csv_dir}/trajectory.csv", float_precision="round_trip")
    assert len(c) == len(h5) == 5 * 201
    for col in c.columns:
        if col == "phase":
            assert (np.array(phase_names)[h5["phase"].to_numpy()] == c["phase"].to_numpy()).all()
        elif col == "uav":
            assert (h5["uav"].to_numpy() == c["uav"].to_numpy()).all()
        else:
            # shortest round-trip text in the CSV: exactly the same doubles
            assert np.array_equal(h5[col].to_numpy(np.float64), c[col].to_numpy(np.float64)), col
    # the same run, the same hash, whatever the format
    import json
    m_csv = json.load(open(f"{csv_dir}/metrics.json"))
    m_h5 = json.load(open(f"{h5_dir}/metrics.json"))
    assert m_csv["trajectory_hash"] == m_h5["trajectory_hash"]


def test_record_every_thins_the_file_but_keeps_the_last_tick(sim_run):
    d = sim_run("paper_fig7.json", "--duration", "20", "--trajectory", "hdf5", "--record-every", "10")
    f, df = load_h5(f"{d}/trajectory.h5")
    assert int(f.attrs["record_every"]) == 10
    t = np.unique(df["t_s"].to_numpy())
    assert t[0] == 0 and t[-1] == 20.0
    assert np.allclose(np.diff(t), 1.0)
