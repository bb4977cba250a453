"""Run by ParaView's pvpython: open an .xmf written by flexcms with -output_stress with ParaView's
XDMF readers (XDMFReader and Xdmf3ReaderS) and compare every node array von_mises_NNN_* with
/modes/von_mises/mode_NNN of the .h5 file (h5py). Prints one JSON object per reader: the number of
von Mises arrays found and the largest difference relative to the largest value.
Usage: pvpython pv_read_von_mises.py file.xmf file.h5"""
import json
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import XDMFReader, Xdmf3ReaderS
from vtkmodules.util.numpy_support import vtk_to_numpy

xmf, h5 = sys.argv[1], sys.argv[2]
with h5py.File(h5, "r") as f:
    vm = {k: f["/modes/von_mises"][k][()].astype(float) for k in f["/modes/von_mises"]}
out = {}
for name, make in (("XDMFReader", lambda: XDMFReader(FileNames=[xmf])), ("Xdmf3ReaderS", lambda: Xdmf3ReaderS(FileName=xmf))):
    r = make()
    r.UpdatePipeline()
    d = servermanager.Fetch(r)
    b = d.GetBlock(0) if d.IsA("vtkMultiBlockDataSet") else d
    pd = b.GetPointData()
    names = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
    found, err = 0, 0.0
    for a in names:
        if not a.startswith("von_mises_"):
            continue
        ref = vm.get("mode_" + a.split("_")[2])
        v = vtk_to_numpy(pd.GetArray(a)).astype(float)
        found += 1
        err = max(err, float(np.max(np.abs(v - ref)) / np.max(np.abs(ref))) if ref is not None and ref.shape == v.shape else float("inf"))
    out[name] = {"arrays": found, "expected": len(vm), "err": err}
print("PVJSON " + json.dumps(out))
