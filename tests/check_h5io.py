"""Read the file test_h5io wrote on several ranks with h5py, as users of the results file will:
dtypes, shapes, values (the same formulas of the global index as tests/test_h5io.c), strings
and attributes. Exit status 77 (skipped) when h5py is not available to this interpreter."""
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:
    print(f"check_h5io: skipped, {e} (configure with -DPython3_EXECUTABLE=/usr/bin/python3)")
    sys.exit(77)

NMODES, NDOF = 4, 11


def main(path):
    with h5py.File(path, "r") as f:
        shapes = f["/modes/shapes"]
        assert shapes.dtype == np.float64 and shapes.shape == (NMODES, NDOF), (shapes.dtype, shapes.shape)
        i, j = np.meshgrid(np.arange(NMODES), np.arange(NDOF), indexing="ij")
        assert np.array_equal(shapes[()], 1000.0 * i + j + 0.25)

        strain = f["/fields/strain"][()]
        a, b, c = np.meshgrid(np.arange(NDOF), np.arange(2), np.arange(3), indexing="ij")
        assert strain.shape == (NDOF, 2, 3) and np.array_equal(strain, -(100.0 * a + 10.0 * b + c) - 0.5)

        node = f["/dofmap/node"]
        assert node.dtype == np.int64 and np.array_equal(node[()], 7 * np.arange(NDOF) - 30)
        assert f["/empty"].shape == (0, 3)
        assert np.array_equal(f["/modes/frequency_hz"][()], np.arange(NMODES) + 0.5)
        ids = f["/modes/ids"]
        assert ids.dtype == np.int64 and np.array_equal(ids[()], (10 * np.arange(6) - 1).reshape(2, 3))

        names = list(f["/modes/names"].asstr()[()])
        assert names == ["bending-1", "torsion", "", "axial \u00b5"], names

        def text(v):
            return v.decode() if isinstance(v, bytes) else str(v)

        assert text(f.attrs["program"]) == "flexcms"
        assert text(f["/modes"].attrs["units"]) == "Hz"
        assert f["/modes/shapes"].attrs["scale"] == 1.5 and np.ndim(f["/modes/shapes"].attrs["scale"]) == 0
        run = f["/info/run"]
        assert isinstance(run, h5py.Group)
        assert np.array_equal(run.attrs["reals"], [1.5, -2.25, 1e-300])
        assert run.attrs["ints"].dtype == np.int64 and np.array_equal(run.attrs["ints"], [-5, 0, 123456789])
        assert "/dofmap/short" not in f
    print(f"check_h5io: {path} reads back correctly with h5py {h5py.__version__}")


if __name__ == "__main__":
    main(sys.argv[1])
