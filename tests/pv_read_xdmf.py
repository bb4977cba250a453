"""Run by ParaView's pvpython: open an .xmf written by flexcms with ParaView's two XDMF readers
(XDMFReader, the Xdmf2 one ParaView offers for .xmf, and Xdmf3ReaderS) and compare what they
load with the .h5 file (h5py): per loaded grid the point count, the largest coordinate
difference, the cell count, the number of mode arrays and the largest difference of each mode
array from /modes/translations. Prints one JSON object; tests/test_xdmf.py asserts on it.
Usage: pvpython pv_read_xdmf.py file.xmf file.h5"""
import json
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import XDMFReader, Xdmf3ReaderS
from vtkmodules.util.numpy_support import vtk_to_numpy


def leaves(d):
    if d.IsA("vtkCompositeDataSet"):
        it = d.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            yield it.GetCurrentDataObject()
            it.GoToNextItem()
    else:
        yield d


xmf, h5 = sys.argv[1], sys.argv[2]
with h5py.File(h5, "r") as f:
    xyz = f["/mesh/coordinates"][()]
    nm = len(f["/modes/frequency"])
    trans = {f"mode_{j + 1:03d}": f[f"/modes/translations/mode_{j + 1:03d}"][()] for j in range(nm)}
out = {}
for name, make in (("XDMFReader", lambda: XDMFReader(FileNames=[xmf])), ("Xdmf3ReaderS", lambda: Xdmf3ReaderS(FileName=xmf))):
    r = make()
    r.UpdatePipeline()
    grids = []
    for b in leaves(servermanager.Fetch(r)):
        pts = vtk_to_numpy(b.GetPoints().GetData()) if b.GetPoints() else np.zeros((0, 3))
        pd = b.GetPointData()
        names = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
        modes = [a for a in names if a.startswith("mode_")]
        err = 0.0
        for a in modes:
            v = vtk_to_numpy(pd.GetArray(a)).reshape(-1, 3)
            ref = trans.get(a[:8])
            err = max(err, float(np.max(np.abs(v - ref))) if ref is not None and ref.shape == v.shape else float("inf"))
        grids.append({"points": int(len(pts)), "xyz_err": float(np.max(np.abs(pts - xyz))) if pts.shape == xyz.shape else float("inf"),
                      "cells": int(b.GetNumberOfCells()), "modes": len(modes), "mode_err": err})
    out[name] = grids
print("PVJSON " + json.dumps(out))
