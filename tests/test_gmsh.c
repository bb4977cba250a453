/* Tests of the Gmsh MSH 4.1 reader (src/mesh/gmsh.c).

   - Meshes of meshes/ (directory from FLEXCMS_MESHES) against independent truth: node counts
     of structured hex20 grids from the closed formula, bounding boxes, volumes, mid-edge nodes
     at the midpoints of their edges (checks Gmsh's node ordering), tet meshes' Euler
     characteristic V - E + F - T = 1 and nnodes = V + E for tet10, group node counts and
     positions.
   - ASCII and binary copies of the same mesh give identical results.
   - A hand-written mesh exercises sparse node tags, parametric coordinates, dropped nodes,
     unnamed groups, an entity in several groups and skipped sections.
   - Malformed input (mutations, every truncation, random byte flips) always returns an error
     naming the file and the line or byte offset, never crashes. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cms_mesh.h"

static int n_checks = 0, n_fails = 0;

#define EXPECT(cond, ...) \
  do { \
    n_checks++; \
    if (!(cond)) { \
      n_fails++; \
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "FAIL %s:%d: ", __FILE__, __LINE__)); \
      PetscCall(PetscPrintf(PETSC_COMM_SELF, __VA_ARGS__)); \
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "\n")); \
    } \
  } while (0)

static const PetscReal geom_tol = 1e-12; /* relative to the mesh size, exact geometry */

static char meshes_dir[PETSC_MAX_PATH_LEN];
static char tmp_dir[PETSC_MAX_PATH_LEN];

/* Gmsh node ordering: edges of the reference elements (vertex pairs), in the order of the
   mid-edge nodes */
static const int hex20_edges[12][2] = {
  {0, 1},
  {0, 3},
  {0, 4},
  {1, 2},
  {1, 5},
  {2, 3},
  {2, 6},
  {3, 7},
  {4, 5},
  {4, 7},
  {5, 6},
  {6, 7}
};
static const int tet10_edges[6][2] = {
  {0, 1},
  {1, 2},
  {2, 0},
  {3, 0},
  {3, 2},
  {3, 1}
};

static PetscInt NumNodes(CmsElemType t)
{
  switch (t) {
  case CMS_ELEM_TET4: return 4;
  case CMS_ELEM_TET10: return 10;
  case CMS_ELEM_HEX8: return 8;
  case CMS_ELEM_HEX20: return 20;
  case CMS_ELEM_WEDGE6: return 6;
  default: return -1;
  }
}

/* Nodes of a structured nx x ny x nz grid of hex20: vertices plus one node per edge */
static PetscInt Hex20GridNodes(PetscInt nx, PetscInt ny, PetscInt nz)
{
  return (nx + 1) * (ny + 1) * (nz + 1) + nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz;
}

/* Nodes of an nx x ny grid of quad8 */
static PetscInt Quad8GridNodes(PetscInt nx, PetscInt ny)
{
  return (nx + 1) * (ny + 1) + nx * (ny + 1) + (nx + 1) * ny;
}

static PetscErrorCode LoadMesh(const char name[], CmsMesh *mesh)
{
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", meshes_dir, name));
  PetscCall(CmsMeshLoadGmsh(path, mesh));
  PetscFunctionReturn(0);
}

static PetscErrorCode GetGroup(const CmsMesh *mesh, const char name[], PetscInt dim, const CmsGroup **grp)
{
  PetscInt g;

  PetscFunctionBeginUser;
  PetscCall(CmsMeshFindGroup(mesh, name, &g));
  PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "group \"%s\" not found", name);
  *grp = &mesh->groups[g];
  EXPECT((*grp)->dim == dim, "group \"%s\" has dim %" PetscInt_FMT ", expected %" PetscInt_FMT, name, (*grp)->dim, dim);
  PetscFunctionReturn(0);
}

/* Structural invariants every mesh must satisfy */
static PetscErrorCode CheckStructure(const char label[], const CmsMesh *m)
{
  PetscInt *used;
  PetscBool ok = PETSC_TRUE;

  PetscFunctionBeginUser;
  EXPECT(m->nnodes > 0 && m->nelems > 0, "%s: empty mesh", label);
  EXPECT(m->elem_ptr[0] == 0, "%s: elem_ptr[0] = %" PetscInt_FMT, label, m->elem_ptr[0]);
  PetscCall(PetscCalloc1(m->nnodes, &used));
  for (PetscInt e = 0; e < m->nelems; e++) {
    if (m->elem_ptr[e + 1] - m->elem_ptr[e] != NumNodes(m->elem_type[e])) ok = PETSC_FALSE;
    for (PetscInt k = m->elem_ptr[e]; k < m->elem_ptr[e + 1]; k++) {
      if (m->elem_nodes[k] < 0 || m->elem_nodes[k] >= m->nnodes) ok = PETSC_FALSE;
      else used[m->elem_nodes[k]] = 1;
    }
    if (m->elem_group[e] < -1 || m->elem_group[e] >= m->ngroups || (m->elem_group[e] >= 0 && m->groups[m->elem_group[e]].dim != 3)) ok = PETSC_FALSE;
  }
  EXPECT(ok, "%s: inconsistent element arrays", label);
  for (PetscInt i = 0; i < m->nnodes; i++) EXPECT(used[i], "%s: node %" PetscInt_FMT " not used by any element", label, i);
  for (PetscInt i = 1; i < m->nnodes; i++) EXPECT(m->node_ids[i] != m->node_ids[i - 1], "%s: repeated node id", label);
  for (PetscInt g = 0; g < m->ngroups; g++) {
    const CmsGroup *grp = &m->groups[g];
    for (PetscInt i = 0; i < grp->nnodes; i++) {
      EXPECT(grp->nodes[i] >= 0 && grp->nodes[i] < m->nnodes, "%s: group %s node out of range", label, grp->name);
      if (i) EXPECT(grp->nodes[i] > grp->nodes[i - 1], "%s: group %s nodes not sorted unique", label, grp->name);
    }
    if (g) EXPECT(grp->dim > m->groups[g - 1].dim || (grp->dim == m->groups[g - 1].dim && grp->tag > m->groups[g - 1].tag), "%s: groups not sorted by (dim, tag)", label);
  }
  PetscCall(PetscFree(used));
  PetscFunctionReturn(0);
}

static void BoundingBox(const CmsMesh *m, PetscReal lo[3], PetscReal hi[3])
{
  for (int k = 0; k < 3; k++) {
    lo[k] = PETSC_MAX_REAL;
    hi[k] = PETSC_MIN_REAL;
  }
  for (PetscInt i = 0; i < m->nnodes; i++)
    for (int k = 0; k < 3; k++) {
      lo[k] = PetscMin(lo[k], m->coords[3 * i + k]);
      hi[k] = PetscMax(hi[k], m->coords[3 * i + k]);
    }
}

static PetscErrorCode CheckBox(const char label[], const CmsMesh *m, const PetscReal lo_ref[3], const PetscReal hi_ref[3])
{
  PetscReal lo[3], hi[3], size = 0;

  PetscFunctionBeginUser;
  BoundingBox(m, lo, hi);
  for (int k = 0; k < 3; k++) size = PetscMax(size, hi_ref[k] - lo_ref[k]);
  for (int k = 0; k < 3; k++)
    EXPECT(PetscAbsReal(lo[k] - lo_ref[k]) < geom_tol * size && PetscAbsReal(hi[k] - hi_ref[k]) < geom_tol * size, "%s: bounding box [%g, %g] in direction %d, expected [%g, %g]", label, (double)lo[k], (double)hi[k], k, (double)lo_ref[k], (double)hi_ref[k]);
  PetscFunctionReturn(0);
}

static const PetscReal *X(const CmsMesh *m, PetscInt e, PetscInt a)
{
  return &m->coords[3 * m->elem_nodes[m->elem_ptr[e] + a]];
}

static PetscReal Det3(const PetscReal a[3], const PetscReal b[3], const PetscReal c[3])
{
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

static void Sub(const PetscReal a[3], const PetscReal b[3], PetscReal d[3])
{
  for (int k = 0; k < 3; k++) d[k] = a[k] - b[k];
}

/* Mid-edge nodes at edge midpoints (straight-sided meshes), positive orientation, and the
   total volume: tets exactly, hexes of axis-aligned boxes, wedges extruded along z. */
static PetscErrorCode CheckGeometry(const char label[], const CmsMesh *m, PetscReal size, PetscReal volume_ref)
{
  PetscReal volume = 0, worst_mid = 0;
  PetscInt  bad_orient = 0;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < m->nelems; e++) {
    PetscReal d1[3], d2[3], d3[3], det = 0;
    switch (m->elem_type[e]) {
    case CMS_ELEM_TET4:
    case CMS_ELEM_TET10:
      Sub(X(m, e, 1), X(m, e, 0), d1);
      Sub(X(m, e, 2), X(m, e, 0), d2);
      Sub(X(m, e, 3), X(m, e, 0), d3);
      det = Det3(d1, d2, d3);
      volume += det / 6;
      break;
    case CMS_ELEM_HEX8:
    case CMS_ELEM_HEX20: {
      PetscReal lo[3] = {PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL}, hi[3] = {PETSC_MIN_REAL, PETSC_MIN_REAL, PETSC_MIN_REAL};
      for (PetscInt a = 0; a < 8; a++)
        for (int k = 0; k < 3; k++) {
          lo[k] = PetscMin(lo[k], X(m, e, a)[k]);
          hi[k] = PetscMax(hi[k], X(m, e, a)[k]);
        }
      Sub(X(m, e, 1), X(m, e, 0), d1);
      Sub(X(m, e, 3), X(m, e, 0), d2);
      Sub(X(m, e, 4), X(m, e, 0), d3);
      det = Det3(d1, d2, d3);
      volume += (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    } break;
    case CMS_ELEM_WEDGE6:
      Sub(X(m, e, 1), X(m, e, 0), d1);
      Sub(X(m, e, 2), X(m, e, 0), d2);
      Sub(X(m, e, 3), X(m, e, 0), d3);
      det = Det3(d1, d2, d3);
      volume += 0.5 * PetscAbsReal(d1[0] * d2[1] - d1[1] * d2[0]) * PetscAbsReal(d3[2]);
      break;
    default: break;
    }
    if (!(det > 0)) bad_orient++;
    if (m->elem_type[e] == CMS_ELEM_HEX20 || m->elem_type[e] == CMS_ELEM_TET10) {
      PetscBool hex = (PetscBool)(m->elem_type[e] == CMS_ELEM_HEX20);
      PetscInt  nv = hex ? 8 : 4, ne = hex ? 12 : 6;
      for (PetscInt j = 0; j < ne; j++) {
        const int *ed = hex ? hex20_edges[j] : tet10_edges[j];
        for (int k = 0; k < 3; k++) worst_mid = PetscMax(worst_mid, PetscAbsReal(X(m, e, nv + j)[k] - 0.5 * (X(m, e, ed[0])[k] + X(m, e, ed[1])[k])));
      }
    }
  }
  EXPECT(bad_orient == 0, "%s: %" PetscInt_FMT " elements with non-positive orientation", label, bad_orient);
  EXPECT(worst_mid < geom_tol * size, "%s: mid-edge node off its edge midpoint by %g", label, (double)worst_mid);
  EXPECT(PetscAbsReal(volume - volume_ref) < 1e-10 * volume_ref, "%s: volume %.15g, expected %.15g", label, (double)volume, (double)volume_ref);
  PetscFunctionReturn(0);
}

static int CompareInt64(const void *a, const void *b)
{
  int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
  return (x > y) - (x < y);
}

static PetscInt CountUnique(int64_t *v, PetscInt n)
{
  PetscInt u = 0;
  qsort(v, (size_t)n, sizeof(int64_t), CompareInt64);
  for (PetscInt i = 0; i < n; i++)
    if (!i || v[i] != v[i - 1]) u++;
  return u;
}

/* Tet meshes of a ball: V - E + F - T = 1; tet10 carries one node per vertex and edge. */
static PetscErrorCode CheckTetTopology(const char label[], const CmsMesh *m)
{
  int64_t *vk, *ek, *fk, n = m->nnodes;
  PetscInt T = m->nelems, V, E, F;
  PetscBool quadratic = (PetscBool)(m->elem_type[0] == CMS_ELEM_TET10);

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(4 * T, &vk, 6 * T, &ek, 4 * T, &fk));
  for (PetscInt e = 0; e < T; e++) {
    const PetscInt *v = &m->elem_nodes[m->elem_ptr[e]];
    static const int faces[4][3] = {
      {0, 1, 2},
      {0, 1, 3},
      {0, 2, 3},
      {1, 2, 3}
    };
    for (int a = 0; a < 4; a++) vk[4 * e + a] = v[a];
    for (int j = 0; j < 6; j++) {
      int64_t a = v[tet10_edges[j][0]], b = v[tet10_edges[j][1]];
      ek[6 * e + j] = a < b ? a * n + b : b * n + a;
    }
    for (int f = 0; f < 4; f++) {
      int64_t t[3] = {v[faces[f][0]], v[faces[f][1]], v[faces[f][2]]};
      qsort(t, 3, sizeof(int64_t), CompareInt64);
      fk[4 * e + f] = (t[0] * n + t[1]) * n + t[2];
    }
  }
  V = CountUnique(vk, 4 * T);
  E = CountUnique(ek, 6 * T);
  F = CountUnique(fk, 4 * T);
  EXPECT(V - E + F - T == 1, "%s: Euler characteristic V - E + F - T = %" PetscInt_FMT " - %" PetscInt_FMT " + %" PetscInt_FMT " - %" PetscInt_FMT " != 1", label, V, E, F, T);
  if (quadratic) EXPECT(m->nnodes == V + E, "%s: %" PetscInt_FMT " nodes, expected V + E = %" PetscInt_FMT, label, m->nnodes, V + E);
  else EXPECT(m->nnodes == V, "%s: %" PetscInt_FMT " nodes, expected V = %" PetscInt_FMT, label, m->nnodes, V);
  PetscCall(PetscFree3(vk, ek, fk));
  PetscFunctionReturn(0);
}

/* Group on the plane x[dir] = value (or = value2): its nodes lie there, and it holds every
   mesh node there. */
static PetscErrorCode CheckPlaneGroup(const char label[], const CmsMesh *m, const char name[], PetscInt dir, PetscReal value, PetscReal value2, PetscReal size, PetscInt nexpect)
{
  const CmsGroup *grp;
  PetscInt        off = 0, on = 0;

  PetscFunctionBeginUser;
  PetscCall(GetGroup(m, name, 2, &grp));
  for (PetscInt i = 0; i < grp->nnodes; i++) {
    PetscReal x = m->coords[3 * grp->nodes[i] + dir];
    if (PetscAbsReal(x - value) > geom_tol * size && PetscAbsReal(x - value2) > geom_tol * size) off++;
  }
  for (PetscInt i = 0; i < m->nnodes; i++) {
    PetscReal x = m->coords[3 * i + dir];
    if (PetscAbsReal(x - value) <= geom_tol * size || PetscAbsReal(x - value2) <= geom_tol * size) on++;
  }
  EXPECT(off == 0, "%s: %" PetscInt_FMT " nodes of group %s off its plane", label, off, name);
  EXPECT(on == grp->nnodes, "%s: group %s has %" PetscInt_FMT " nodes, the mesh has %" PetscInt_FMT " on its plane", label, name, grp->nnodes, on);
  if (nexpect >= 0) EXPECT(grp->nnodes == nexpect, "%s: group %s has %" PetscInt_FMT " nodes, expected %" PetscInt_FMT, label, name, grp->nnodes, nexpect);
  EXPECT(grp->ndropped == 0, "%s: group %s dropped %" PetscInt_FMT " nodes", label, name, grp->ndropped);
  PetscFunctionReturn(0);
}

/* Every solid element in the volume group `name`, which holds all nodes */
static PetscErrorCode CheckSingleVolume(const char label[], const CmsMesh *m, const char name[])
{
  const CmsGroup *grp;
  PetscInt        g, bad = 0;

  PetscFunctionBeginUser;
  PetscCall(GetGroup(m, name, 3, &grp));
  PetscCall(CmsMeshFindGroup(m, name, &g));
  for (PetscInt e = 0; e < m->nelems; e++)
    if (m->elem_group[e] != g) bad++;
  EXPECT(bad == 0, "%s: %" PetscInt_FMT " elements not in group %s", label, bad, name);
  EXPECT(grp->nnodes == m->nnodes && grp->ndropped == 0, "%s: volume group %s has %" PetscInt_FMT " nodes (dropped %" PetscInt_FMT "), mesh %" PetscInt_FMT, label, name, grp->nnodes, grp->ndropped, m->nnodes);
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckAllType(const char label[], const CmsMesh *m, CmsElemType t, PetscInt nelems)
{
  PetscInt bad = 0;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < m->nelems; e++)
    if (m->elem_type[e] != t) bad++;
  EXPECT(bad == 0, "%s: %" PetscInt_FMT " elements of the wrong type", label, bad);
  if (nelems >= 0) EXPECT(m->nelems == nelems, "%s: %" PetscInt_FMT " elements, expected %" PetscInt_FMT, label, m->nelems, nelems);
  PetscFunctionReturn(0);
}

static PetscErrorCode Report(const char name[], const CmsMesh *m)
{
  PetscInt count[CMS_ELEM_NTYPES] = {0};
  const char *tn[CMS_ELEM_NTYPES] = {"tet4", "tet10", "hex8", "hex20", "wedge6"};

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < m->nelems; e++) count[m->elem_type[e]]++;
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "%-22s nodes %6" PetscInt_FMT "  dof %6" PetscInt_FMT "  elements %6" PetscInt_FMT " ", name, m->nnodes, 3 * m->nnodes, m->nelems));
  for (int t = 0; t < CMS_ELEM_NTYPES; t++)
    if (count[t]) PetscCall(PetscPrintf(PETSC_COMM_SELF, " %s %" PetscInt_FMT, tn[t], count[t]));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  groups"));
  for (PetscInt g = 0; g < m->ngroups; g++) PetscCall(PetscPrintf(PETSC_COMM_SELF, " %s(%" PetscInt_FMT "d,%" PetscInt_FMT ")", m->groups[g].name, m->groups[g].dim, m->groups[g].nnodes));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "\n"));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestCantilever(void)
{
  CmsMesh         m;
  const CmsGroup *g;
  PetscReal       lo[3] = {0, 0, 0}, hi[3] = {1.0, 0.02, 0.02};

  PetscFunctionBeginUser;
  PetscCall(LoadMesh("cantilever_hex20.msh", &m));
  PetscCall(Report("cantilever_hex20.msh", &m));
  PetscCall(CheckStructure("cantilever", &m));
  PetscCall(CheckAllType("cantilever", &m, CMS_ELEM_HEX20, 50 * 2 * 2));
  EXPECT(m.nnodes == Hex20GridNodes(50, 2, 2), "cantilever: %" PetscInt_FMT " nodes, expected %" PetscInt_FMT, m.nnodes, Hex20GridNodes(50, 2, 2));
  PetscCall(CheckBox("cantilever", &m, lo, hi));
  PetscCall(CheckGeometry("cantilever", &m, 1.0, 1.0 * 0.02 * 0.02));
  PetscCall(CheckSingleVolume("cantilever", &m, "bar"));
  PetscCall(CheckPlaneGroup("cantilever", &m, "root", 0, 0.0, 0.0, 1.0, Quad8GridNodes(2, 2)));
  PetscCall(CheckPlaneGroup("cantilever", &m, "tip", 0, 1.0, 1.0, 1.0, Quad8GridNodes(2, 2)));
  PetscCall(GetGroup(&m, "root", 2, &g));
  EXPECT(m.ngroups == 3, "cantilever: %" PetscInt_FMT " groups", m.ngroups);
  PetscCall(CmsMeshDestroy(&m));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestCubeHex20(void)
{
  CmsMesh   m;
  PetscReal lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};

  PetscFunctionBeginUser;
  PetscCall(LoadMesh("cube_hex20.msh", &m));
  PetscCall(Report("cube_hex20.msh", &m));
  PetscCall(CheckStructure("cube_hex20", &m));
  PetscCall(CheckAllType("cube_hex20", &m, CMS_ELEM_HEX20, 64));
  EXPECT(m.nnodes == Hex20GridNodes(4, 4, 4), "cube_hex20: %" PetscInt_FMT " nodes, expected %" PetscInt_FMT, m.nnodes, Hex20GridNodes(4, 4, 4));
  PetscCall(CheckBox("cube_hex20", &m, lo, hi));
  PetscCall(CheckGeometry("cube_hex20", &m, 1.0, 1.0));
  PetscCall(CheckSingleVolume("cube_hex20", &m, "cube"));
  PetscCall(CheckPlaneGroup("cube_hex20", &m, "xmin", 0, 0.0, 0.0, 1.0, Quad8GridNodes(4, 4)));
  PetscCall(CheckPlaneGroup("cube_hex20", &m, "xmax", 0, 1.0, 1.0, 1.0, Quad8GridNodes(4, 4)));
  PetscCall(CmsMeshDestroy(&m));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestFV52(void)
{
  CmsMesh   m;
  PetscReal lo[3] = {0, 0, 0}, hi[3] = {10, 10, 1};

  PetscFunctionBeginUser;
  PetscCall(LoadMesh("fv52_hex20.msh", &m));
  PetscCall(Report("fv52_hex20.msh", &m));
  PetscCall(CheckStructure("fv52", &m));
  PetscCall(CheckAllType("fv52", &m, CMS_ELEM_HEX20, 8 * 8 * 2));
  EXPECT(m.nnodes == Hex20GridNodes(8, 8, 2), "fv52: %" PetscInt_FMT " nodes, expected %" PetscInt_FMT, m.nnodes, Hex20GridNodes(8, 8, 2));
  PetscCall(CheckBox("fv52", &m, lo, hi));
  PetscCall(CheckGeometry("fv52", &m, 10.0, 100.0));
  PetscCall(CheckSingleVolume("fv52", &m, "plate"));
  PetscCall(CheckPlaneGroup("fv52", &m, "xfaces", 0, 0.0, 10.0, 10.0, 2 * Quad8GridNodes(8, 2)));
  PetscCall(CheckPlaneGroup("fv52", &m, "yfaces", 1, 0.0, 10.0, 10.0, 2 * Quad8GridNodes(8, 2)));
  PetscCall(CmsMeshDestroy(&m));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestTetMesh(const char file[], CmsElemType type, const PetscReal hi[3], const char volume_group[], const char face_lo[], const char face_hi[], PetscInt min_nodes, PetscInt max_nodes)
{
  CmsMesh   m;
  PetscReal lo[3] = {0, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(LoadMesh(file, &m));
  PetscCall(Report(file, &m));
  PetscCall(CheckStructure(file, &m));
  PetscCall(CheckAllType(file, &m, type, -1));
  PetscCall(CheckBox(file, &m, lo, hi));
  PetscCall(CheckGeometry(file, &m, hi[0], hi[0] * hi[1] * hi[2]));
  PetscCall(CheckTetTopology(file, &m));
  PetscCall(CheckSingleVolume(file, &m, volume_group));
  if (face_lo) PetscCall(CheckPlaneGroup(file, &m, face_lo, 0, 0.0, 0.0, hi[0], -1));
  if (face_hi) PetscCall(CheckPlaneGroup(file, &m, face_hi, 0, hi[0], hi[0], hi[0], -1));
  EXPECT(m.nnodes >= min_nodes && m.nnodes <= max_nodes, "%s: %" PetscInt_FMT " nodes, expected %" PetscInt_FMT "..%" PetscInt_FMT, file, m.nnodes, min_nodes, max_nodes);
  PetscCall(CmsMeshDestroy(&m));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestMixed(void)
{
  CmsMesh         m;
  const CmsGroup *steel, *alu, *base, *origin;
  PetscInt        gs, ga, nhex = 0, nwedge = 0, bad = 0;
  PetscReal       lo[3] = {0, 0, 0}, hi[3] = {2, 1, 1};

  PetscFunctionBeginUser;
  PetscCall(LoadMesh("mixed_small.msh", &m));
  PetscCall(Report("mixed_small.msh", &m));
  PetscCall(CheckStructure("mixed", &m));
  PetscCall(CheckBox("mixed", &m, lo, hi));
  PetscCall(CheckGeometry("mixed", &m, 2.0, 2.0));
  /* 2 x 2 quads and 2 x 2 x 2 triangles extruded in 2 layers on a 5 x 3 x 3 node grid */
  EXPECT(m.nnodes == 45, "mixed: %" PetscInt_FMT " nodes, expected 45", m.nnodes);
  PetscCall(GetGroup(&m, "steel", 3, &steel));
  PetscCall(GetGroup(&m, "alu", 3, &alu));
  PetscCall(GetGroup(&m, "base", 2, &base));
  PetscCall(GetGroup(&m, "origin", 0, &origin));
  PetscCall(CmsMeshFindGroup(&m, "steel", &gs));
  PetscCall(CmsMeshFindGroup(&m, "alu", &ga));
  for (PetscInt e = 0; e < m.nelems; e++) {
    if (m.elem_type[e] == CMS_ELEM_HEX8) {
      nhex++;
      if (m.elem_group[e] != gs) bad++;
      for (PetscInt a = 0; a < 8; a++)
        if (X(&m, e, a)[0] > 1 + geom_tol) bad++;
    } else if (m.elem_type[e] == CMS_ELEM_WEDGE6) {
      nwedge++;
      if (m.elem_group[e] != ga) bad++;
      for (PetscInt a = 0; a < 6; a++)
        if (X(&m, e, a)[0] < 1 - geom_tol) bad++;
    } else bad++;
  }
  EXPECT(nhex == 8 && nwedge == 16 && bad == 0, "mixed: %" PetscInt_FMT " hex8, %" PetscInt_FMT " wedge6 (expected 8, 16), %" PetscInt_FMT " misplaced", nhex, nwedge, bad);
  EXPECT(steel->nnodes == 27 && alu->nnodes == 27, "mixed: steel %" PetscInt_FMT " alu %" PetscInt_FMT " nodes, expected 27 each", steel->nnodes, alu->nnodes);
  EXPECT(base->nnodes == 15, "mixed: base has %" PetscInt_FMT " nodes, expected 15", base->nnodes);
  for (PetscInt i = 0; i < base->nnodes; i++) EXPECT(m.coords[3 * base->nodes[i] + 2] == 0.0, "mixed: base node off z = 0");
  EXPECT(origin->nnodes == 1 && origin->ndropped == 0, "mixed: origin has %" PetscInt_FMT " nodes", origin->nnodes);
  if (origin->nnodes == 1) {
    const PetscReal *x = &m.coords[3 * origin->nodes[0]];
    EXPECT(x[0] == 0 && x[1] == 0 && x[2] == 0, "mixed: origin node at (%g, %g, %g)", (double)x[0], (double)x[1], (double)x[2]);
  }
  PetscCall(CmsMeshDestroy(&m));
  PetscFunctionReturn(0);
}

/* ASCII and binary copies give the same mesh (coordinates up to ASCII printing round-off) */
static PetscErrorCode TestAsciiBinary(const char ascii[], const char binary[])
{
  CmsMesh   a, b;
  PetscBool same = PETSC_TRUE;
  PetscReal dx   = 0;

  PetscFunctionBeginUser;
  PetscCall(LoadMesh(ascii, &a));
  PetscCall(LoadMesh(binary, &b));
  EXPECT(a.nnodes == b.nnodes && a.nelems == b.nelems && a.ngroups == b.ngroups && a.elem_ptr[a.nelems] == b.elem_ptr[b.nelems], "%s vs %s: sizes differ", ascii, binary);
  if (a.nnodes == b.nnodes && a.nelems == b.nelems && a.ngroups == b.ngroups && a.elem_ptr[a.nelems] == b.elem_ptr[b.nelems]) {
    for (PetscInt i = 0; i < a.nnodes; i++) {
      if (a.node_ids[i] != b.node_ids[i]) same = PETSC_FALSE;
      for (int k = 0; k < 3; k++) dx = PetscMax(dx, PetscAbsReal(a.coords[3 * i + k] - b.coords[3 * i + k]));
    }
    for (PetscInt e = 0; e < a.nelems; e++)
      if (a.elem_type[e] != b.elem_type[e] || a.elem_ids[e] != b.elem_ids[e] || a.elem_group[e] != b.elem_group[e] || a.elem_ptr[e + 1] != b.elem_ptr[e + 1]) same = PETSC_FALSE;
    for (PetscInt k = 0; k < a.elem_ptr[a.nelems]; k++)
      if (a.elem_nodes[k] != b.elem_nodes[k]) same = PETSC_FALSE;
    for (PetscInt g = 0; g < a.ngroups; g++) {
      const CmsGroup *ga = &a.groups[g], *gb = &b.groups[g];
      if (strcmp(ga->name, gb->name) || ga->dim != gb->dim || ga->tag != gb->tag || ga->nnodes != gb->nnodes || ga->ndropped != gb->ndropped) same = PETSC_FALSE;
      else
        for (PetscInt i = 0; i < ga->nnodes; i++)
          if (ga->nodes[i] != gb->nodes[i]) same = PETSC_FALSE;
    }
    EXPECT(same, "%s vs %s: nodes, elements or groups differ", ascii, binary);
    EXPECT(dx <= 1e-15, "%s vs %s: coordinates differ by %g", ascii, binary, (double)dx);
  }
  PetscCall(CmsMeshDestroy(&a));
  PetscCall(CmsMeshDestroy(&b));
  PetscFunctionReturn(0);
}

/* Hand-written mesh: sparse tags (dense map is not used: max tag 5000000), parametric
   coordinates on a surface and a volume block, a node on point entity 2 and a node in the
   volume not used by any element (both dropped), an unnamed surface group 7, a volume entity
   listed in groups 32, 31, 33 (elements get 32, "solid_too"), sections to skip. */
static const char hand_mesh[] = "$MeshFormat\n"
                                "4.1 0 8\n"
                                "$EndMeshFormat\n"
                                "$Comments\n"
                                "not a $Nodes section\n"
                                "$EndComments\n"
                                "$PhysicalNames\n"
                                "4\n"
                                "0 11 \"corner\"\n"
                                "2 21 \"bottom\"\n"
                                "3 31 \"solid\"\n"
                                "3 32 \"solid_too\"\n"
                                "$EndPhysicalNames\n"
                                "$Entities\n"
                                "2 0 1 1\n"
                                "1 0 0 0 1 11\n"
                                "2 5 5 5 1 11\n"
                                "1 0 0 0 1 1 0 2 21 7 0\n"
                                "1 0 0 0 1 1 1 3 32 31 33 1 1\n"
                                "$EndEntities\n"
                                "$Nodes\n"
                                "4 7 3 5000000\n"
                                "0 1 0 1\n"
                                "100\n"
                                "0 0 0\n"
                                "0 2 0 1\n"
                                "5000000\n"
                                "5 5 5\n"
                                "2 1 1 2\n"
                                "30\n"
                                "40\n"
                                "1 0 0 0.5 0.25\n"
                                "0 1 0 0.125 0.75\n"
                                "3 1 1 3\n"
                                "55\n"
                                "3\n"
                                "7\n"
                                "9 9 9 0.1 0.2 0.3\n"
                                "0 0 1 0.4 0.5 0.6\n"
                                "1 1 1 0.7 0.8 0.9\n"
                                "$EndNodes\n"
                                "$Elements\n"
                                "3 5 1 20\n"
                                "0 1 15 1\n"
                                "20 100\n"
                                "2 1 2 2\n"
                                "5 100 30 40\n"
                                "6 30 40 5000000\n"
                                "3 1 4 2\n"
                                "1 100 30 40 3\n"
                                "2 30 40 3 7\n"
                                "$EndElements\n"
                                "$Periodic\n"
                                "0\n"
                                "$EndPeriodic\n"
                                "$NodeData\n"
                                "1\n"
                                "\"disp\"\n"
                                "1\n"
                                "0.0\n"
                                "3\n"
                                "0\n"
                                "1\n"
                                "2\n"
                                "100 1.0\n"
                                "30 2.0\n"
                                "$EndNodeData\n";

static PetscErrorCode WriteFile(const char path[], const char *data, size_t len)
{
  FILE *fp = fopen(path, "wb");

  PetscFunctionBeginUser;
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  if (len) PetscCheck(fwrite(data, 1, len, fp) == len, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", path);
  PetscCheck(!fclose(fp), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot close %s", path);
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadWholeFile(const char path[], char **data, size_t *len)
{
  FILE *fp = fopen(path, "rb");
  long  n;

  PetscFunctionBeginUser;
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot open %s", path);
  fseek(fp, 0, SEEK_END);
  n = ftell(fp);
  fseek(fp, 0, SEEK_SET);
  PetscCall(PetscMalloc1((size_t)n + 1, data));
  *len = fread(*data, 1, (size_t)n, fp);
  fclose(fp);
  PetscCheck(*len == (size_t)n, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "short read of %s", path);
  (*data)[n] = 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode TestHandMesh(void)
{
  char            path[PETSC_MAX_PATH_LEN];
  CmsMesh         m;
  const CmsGroup *g;
  PetscInt        gi;
  const PetscInt  ids[5]   = {100, 30, 40, 3, 7};
  const PetscReal xyz[15]  = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  const PetscInt  conn[8]  = {0, 1, 2, 3, 1, 2, 3, 4};
  PetscBool       ok       = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/hand.msh", tmp_dir));
  PetscCall(WriteFile(path, hand_mesh, strlen(hand_mesh)));
  PetscCall(CmsMeshLoadGmsh(path, &m));
  PetscCall(CheckStructure("hand", &m));
  EXPECT(m.nnodes == 5 && m.nelems == 2, "hand: %" PetscInt_FMT " nodes %" PetscInt_FMT " elements, expected 5, 2", m.nnodes, m.nelems);
  if (m.nnodes == 5 && m.nelems == 2) {
    for (PetscInt i = 0; i < 5; i++) {
      if (m.node_ids[i] != ids[i]) ok = PETSC_FALSE;
      for (int k = 0; k < 3; k++)
        if (m.coords[3 * i + k] != xyz[3 * i + k]) ok = PETSC_FALSE;
    }
    for (PetscInt k = 0; k < 8; k++)
      if (m.elem_nodes[k] != conn[k]) ok = PETSC_FALSE;
    EXPECT(ok, "hand: node ids, coordinates or connectivity wrong (file order compaction, parametric skip)");
    EXPECT(m.elem_ids[0] == 1 && m.elem_ids[1] == 2 && m.elem_type[0] == CMS_ELEM_TET4, "hand: element ids/types");
  }
  /* groups sorted by (dim, tag): corner(0,11) 7(2,7) bottom(2,21) solid(3,31) solid_too(3,32) 33(3,33) */
  EXPECT(m.ngroups == 6, "hand: %" PetscInt_FMT " groups, expected 6", m.ngroups);
  PetscCall(GetGroup(&m, "corner", 0, &g));
  EXPECT(g->nnodes == 1 && g->nodes[0] == 0 && g->ndropped == 1, "hand: corner has %" PetscInt_FMT " nodes, %" PetscInt_FMT " dropped, expected 1, 1", g->nnodes, g->ndropped);
  PetscCall(GetGroup(&m, "7", 2, &g));
  EXPECT(g->tag == 7 && g->nnodes == 3 && g->ndropped == 1, "hand: unnamed group 7 has %" PetscInt_FMT " nodes, %" PetscInt_FMT " dropped", g->nnodes, g->ndropped);
  PetscCall(GetGroup(&m, "bottom", 2, &g));
  EXPECT(g->nnodes == 3 && g->nodes[0] == 0 && g->nodes[1] == 1 && g->nodes[2] == 2 && g->ndropped == 1, "hand: bottom nodes wrong");
  PetscCall(GetGroup(&m, "33", 3, &g));
  EXPECT(g->nnodes == 5 && g->ndropped == 0, "hand: group 33 has %" PetscInt_FMT " nodes", g->nnodes);
  PetscCall(CmsMeshFindGroup(&m, "solid_too", &gi));
  EXPECT(gi >= 0 && m.elem_group[0] == gi && m.elem_group[1] == gi, "hand: element group is not the first listed physical group (solid_too)");
  PetscCall(CmsMeshFindGroup(&m, "no_such_group", &gi));
  EXPECT(gi == -1, "hand: CmsMeshFindGroup of a missing group gave %" PetscInt_FMT, gi);
  PetscCall(CmsMeshDestroy(&m));

  /* no physical groups at all: elem_group -1 and no groups */
  {
    const char *nogroups = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 1\n1 0 0 0 1 1 1 0 0\n$EndEntities\n"
                           "$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n"
                           "$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n";
    PetscCall(WriteFile(path, nogroups, strlen(nogroups)));
    PetscCall(CmsMeshLoadGmsh(path, &m));
    EXPECT(m.ngroups == 0 && m.nelems == 1 && m.elem_group[0] == -1, "no groups: %" PetscInt_FMT " groups, elem_group %" PetscInt_FMT, m.ngroups, m.elem_group[0]);
    PetscCall(CmsMeshDestroy(&m));
  }
  PetscCall(CmsMeshDestroy(&m)); /* destroying twice is harmless */
  unlink(path);
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Malformed input */

static PetscInt n_bad = 0;

/* Load must fail (code: expected error class, 0 for any), quietly, with a message naming the
   file and a position, and containing `substr` when given. Returns nothing on success: the
   test counts a failure instead. */
static PetscErrorCode ExpectFailure(const char label[], const char path[], PetscErrorCode code, const char where[], const char substr[])
{
  CmsMesh        m;
  PetscErrorCode ierr;
  char          *msg = NULL;

  PetscFunctionBeginUser;
  n_bad++;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = CmsMeshLoadGmsh(path, &m);
  PetscCall(PetscPopErrorHandler());
  EXPECT(ierr != 0, "%s: malformed mesh accepted", label);
  if (!ierr) {
    PetscCall(CmsMeshDestroy(&m));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscErrorMessage(ierr, NULL, &msg));
  EXPECT(msg && strstr(msg, path), "%s: message does not name the file: %s", label, msg ? msg : "(none)");
  if (code) EXPECT(ierr == code, "%s: error code %d, expected %d (%s)", label, (int)ierr, (int)code, msg ? msg : "");
  if (where) EXPECT(msg && strstr(msg, where), "%s: message has no '%s': %s", label, where, msg ? msg : "(none)");
  if (substr) EXPECT(msg && strstr(msg, substr), "%s: message has no '%s': %s", label, substr, msg ? msg : "(none)");
  EXPECT(m.nnodes == 0 && m.nelems == 0 && m.ngroups == 0 && !m.coords && !m.groups, "%s: mesh not left empty after an error", label);
  PetscFunctionReturn(0);
}

/* hand_mesh with `find` replaced by `repl` (each must occur in it) */
static PetscErrorCode Mutate(const char label[], const char *find, const char *repl, const char *find2, const char *repl2, PetscErrorCode code, const char substr[])
{
  char        path[PETSC_MAX_PATH_LEN], *buf, *tmp;
  size_t      n = strlen(hand_mesh) + strlen(repl) + (repl2 ? strlen(repl2) : 0) + 1;
  const char *at;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(n, &buf, n, &tmp));
  at = strstr(hand_mesh, find);
  PetscCheck(at, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: '%s' not in the test mesh", label, find);
  snprintf(buf, n, "%.*s%s%s", (int)(at - hand_mesh), hand_mesh, repl, at + strlen(find));
  if (find2) {
    at = strstr(buf, find2);
    PetscCheck(at, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: '%s' not in the test mesh", label, find2);
    snprintf(tmp, n, "%.*s%s%s", (int)(at - buf), buf, repl2, at + strlen(find2));
    memcpy(buf, tmp, strlen(tmp) + 1);
  }
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s.msh", tmp_dir, label));
  PetscCall(WriteFile(path, buf, strlen(buf)));
  PetscCall(ExpectFailure(label, path, code, strstr(buf, "4.1 1 8") ? "byte offset" : "line ", substr));
  unlink(path);
  PetscCall(PetscFree2(buf, tmp));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestMalformedAscii(void)
{
  PetscFunctionBeginUser;
  PetscCall(Mutate("version22", "4.1 0 8", "2.2 0 8", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "2.2"));
  PetscCall(Mutate("version40", "4.1 0 8", "4.0 0 8", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "4.0"));
  PetscCall(Mutate("filetype", "4.1 0 8", "4.1 2 8", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("nodes_count_high", "4 7 3 5000000", "4 8 3 5000000", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("nodes_count_low", "4 7 3 5000000", "4 6 3 5000000", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("nodes_count_negative", "4 7 3 5000000", "4 -7 3 5000000", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("nodes_count_huge", "4 7 3 5000000", "4 99999999999 3 5000000", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("nodes_count_overflow", "4 7 3 5000000", "4 99999999999999999999999 3 5000000", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("node_blocks_high", "4 7 3 5000000", "5 7 3 5000000", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("node_block_count", "3 1 1 3\n", "3 1 1 4\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("parametric_flag", "3 1 1 3\n", "3 1 2 3\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "parametric"));
  PetscCall(Mutate("parametric_missing", "3 1 1 3\n", "3 1 0 3\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("garbage_coord", "1 0 0 0.5 0.25", "1 0 0x 0.5 0.25", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "0x"));
  PetscCall(Mutate("garbage_word", "0 1 0 0.125 0.75", "0 one 0 0.125 0.75", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "one"));
  PetscCall(Mutate("garbage_node_tag", "1 100 30 40 3", "1 100 3O 40 3", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "3O"));
  PetscCall(Mutate("float_node_tag", "1 100 30 40 3", "1 100 30.5 40 3", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("nan_coord", "\n5 5 5\n", "\nnan 5 5\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "non-finite"));
  PetscCall(Mutate("inf_coord", "0 1 0 0.125 0.75", "0 inf 0 0.125 0.75", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "non-finite"));
  PetscCall(Mutate("huge_coord", "0 1 0 0.125 0.75", "0 1e999 0 0.125 0.75", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "non-finite"));
  PetscCall(Mutate("duplicate_node", "30\n40\n", "30\n30\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "duplicate node tag 30"));
  PetscCall(Mutate("duplicate_node_dense", "\n5000000\n5 5 5", "\n7\n5 5 5", "6 30 40 5000000", "6 30 40 7", PETSC_ERR_FILE_UNEXPECTED, "duplicate node tag 7"));
  PetscCall(Mutate("zero_node_tag", "55\n", "0\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("missing_node", "2 30 40 3 7", "2 30 40 3 8", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "node 8"));
  PetscCall(Mutate("missing_node_surface", "6 30 40 5000000", "6 30 40 5000001", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "5000001"));
  PetscCall(Mutate("pyramid", "3 1 4 2", "3 1 7 2", NULL, NULL, PETSC_ERR_USER_INPUT, "pyramid"));
  PetscCall(Mutate("hex27", "3 1 4 2", "3 1 12 2", NULL, NULL, PETSC_ERR_USER_INPUT, "12 (27-node hexahedron)"));
  PetscCall(Mutate("tet20", "3 1 4 2", "3 1 29 2", NULL, NULL, PETSC_ERR_USER_INPUT, "29"));
  PetscCall(Mutate("prism15", "3 1 4 2", "3 1 18 2", NULL, NULL, PETSC_ERR_USER_INPUT, "18"));
  PetscCall(Mutate("unknown_type", "2 1 2 2", "2 1 99 2", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "99"));
  PetscCall(Mutate("negative_type", "2 1 2 2", "2 1 -2 2", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("type_dim_mismatch", "2 1 2 2", "2 1 4 2", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("elements_count_high", "3 5 1 20", "3 6 1 20", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("elements_count_low", "3 5 1 20", "3 4 1 20", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("element_block_count", "3 1 4 2", "3 1 4 3", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("missing_entity", "3 1 4 2", "3 2 4 2", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "entity"));
  PetscCall(Mutate("entities_count", "2 0 1 1\n", "2 0 2 1\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("entities_phys_count", "1 0 0 0 1 11\n", "1 0 0 0 9 11\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("duplicate_entity", "2 5 5 5 1 11\n", "1 5 5 5 1 11\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "duplicate entity"));
  PetscCall(Mutate("name_unterminated", "\"corner\"", "\"corner", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "unterminated"));
  PetscCall(Mutate("name_unquoted", "\"corner\"", "corner", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("names_count", "$PhysicalNames\n4\n", "$PhysicalNames\n5\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("duplicate_name", "3 32 \"solid_too\"", "3 31 \"solid_too\"", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "duplicate physical name"));
  PetscCall(Mutate("end_nodes", "$EndNodes", "$EndNode", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "$EndNodes"));
  PetscCall(Mutate("extra_data", "$EndNodes", "42\n$EndNodes", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "$EndNodes"));
  PetscCall(Mutate("unterminated_section", "$EndPeriodic", "$EndPeriodix", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "$EndPeriodic"));
  PetscCall(Mutate("stray_end", "$Periodic\n0\n$EndPeriodic\n", "$EndPeriodic\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscCall(Mutate("partitioned", "$Nodes\n", "$PartitionedEntities\n2\n0\n$EndPartitionedEntities\n$Nodes\n", NULL, NULL, PETSC_ERR_USER_INPUT, "PartitionedEntities"));
  PetscCall(Mutate("duplicate_nodes_section", "$Elements\n", "$Nodes\n0 0 0 0\n$EndNodes\n$Elements\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "duplicate"));
  PetscCall(Mutate("duplicate_format_section", "$Elements\n", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "duplicate $MeshFormat"));
  PetscCall(Mutate("no_solid", "3 1 4 2\n1 100 30 40 3\n2 30 40 3 7\n", "", "3 5 1 20", "2 3 1 20", PETSC_ERR_USER_INPUT, "no solid"));
  PetscCall(Mutate("no_elements", "$Elements\n3 5 1 20\n0 1 15 1\n20 100\n2 1 2 2\n5 100 30 40\n6 30 40 5000000\n3 1 4 2\n1 100 30 40 3\n2 30 40 3 7\n$EndElements\n", "", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "no $Elements"));
  PetscCall(Mutate("not_gmsh", "$MeshFormat\n", "$Mesh\n", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, "$MeshFormat"));
  PetscCall(Mutate("binary_flag_on_ascii", "4.1 0 8", "4.1 1 8", NULL, NULL, PETSC_ERR_FILE_UNEXPECTED, NULL));
  PetscFunctionReturn(0);
}

/* A prefix of a file is a valid mesh only when it ends with a complete section after
   $EndElements: its last line is "$End..." and complete. */
static PetscBool IsCompletePrefix(const char *data, size_t len, size_t cut)
{
  size_t end = cut, start;

  while (end > 0 && (data[end - 1] == '\n' || data[end - 1] == ' ' || data[end - 1] == '\r')) end--;
  if (end < cut && end == 0) return PETSC_FALSE;
  if (end < len && !(data[end] == '\n' || data[end] == ' ' || data[end] == '\r')) return PETSC_FALSE;
  for (start = end; start > 0 && data[start - 1] != '\n'; start--) { }
  if (end - start < 4 || memcmp(data + start, "$End", 4)) return PETSC_FALSE;
  for (size_t i = 0; i + 12 <= end; i++)
    if (!memcmp(data + i, "$EndElements", 12)) return PETSC_TRUE;
  return PETSC_FALSE;
}

/* Every truncation of a valid file fails, except at a section boundary after $EndElements,
   where it gives the same mesh as the whole file. */
static PetscErrorCode TestTruncations(const char label[], const char *data, size_t len, size_t stride, const char where[])
{
  char     path[PETSC_MAX_PATH_LEN], name[64];
  CmsMesh  full, part;
  PetscInt ncomplete = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/trunc.msh", tmp_dir));
  PetscCall(WriteFile(path, data, len));
  PetscCall(CmsMeshLoadGmsh(path, &full));
  for (size_t cut = 0; cut < len; cut += stride) {
    PetscCall(WriteFile(path, data, cut));
    PetscCall(PetscSNPrintf(name, sizeof(name), "%s truncated to %zu bytes", label, cut));
    if (IsCompletePrefix(data, len, cut)) {
      PetscCall(CmsMeshLoadGmsh(path, &part));
      EXPECT(part.nnodes == full.nnodes && part.nelems == full.nelems && part.ngroups == full.ngroups, "%s: differs from the whole file", name);
      PetscCall(CmsMeshDestroy(&part));
      ncomplete++;
    } else PetscCall(ExpectFailure(name, path, 0, cut >= 40 ? where : NULL, NULL));
  }
  PetscCall(CmsMeshDestroy(&full));
  PetscCall(PetscInfo(NULL, "%s: %" PetscInt_FMT " truncations at section boundaries accepted\n", label, ncomplete));
  unlink(path);
  PetscFunctionReturn(0);
}

/* Random byte changes: load may succeed or fail, but must not crash or read out of bounds
   (run under valgrind). */
static PetscErrorCode TestFuzz(const char label[], const char *data, size_t len, PetscInt trials, PetscBool printable)
{
  char     path[PETSC_MAX_PATH_LEN], *buf;
  uint64_t state = 88172645463325252ULL;
  PetscInt failed = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/fuzz.msh", tmp_dir));
  PetscCall(PetscMalloc1(len, &buf));
  for (PetscInt t = 0; t < trials; t++) {
    CmsMesh        m;
    PetscErrorCode ierr;
    PetscCall(PetscArraycpy(buf, data, len));
    for (int j = 0; j < 1 + (int)(t % 3); j++) {
      state ^= state << 13;
      state ^= state >> 7;
      state ^= state << 17;
      {
        size_t at = (size_t)(state % len);
        buf[at]   = printable ? " 0123456789-.e$\n\"x"[(state >> 32) % 18] : (char)(state >> 40);
      }
    }
    PetscCall(WriteFile(path, buf, len));
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = CmsMeshLoadGmsh(path, &m);
    PetscCall(PetscPopErrorHandler());
    if (ierr) failed++;
    else {
      PetscCall(CheckStructure(label, &m));
      PetscCall(CmsMeshDestroy(&m));
    }
  }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "fuzz %s: %" PetscInt_FMT " of %" PetscInt_FMT " mutated files rejected, the rest valid\n", label, failed, trials));
  unlink(path);
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

static size_t FindOffset(const char *data, size_t len, const char *key)
{
  size_t n = strlen(key);
  for (size_t i = 0; i + n <= len; i++)
    if (!memcmp(data + i, key, n)) return i + n;
  return 0;
}

static PetscErrorCode TestMalformedBinary(void)
{
  char     src[PETSC_MAX_PATH_LEN], path[PETSC_MAX_PATH_LEN], *data, *buf;
  size_t   len, off;
  uint64_t u;
  int32_t  i32;
  double   nan_value = NAN;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(src, sizeof(src), "%s/mixed_small_bin.msh", meshes_dir));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/bad_bin.msh", tmp_dir));
  PetscCall(ReadWholeFile(src, &data, &len));
  PetscCall(PetscMalloc1(len, &buf));

  /* endianness marker right after "4.1 1 8\n" */
  off = FindOffset(data, len, "4.1 1 8\n");
  PetscCheck(off, PETSC_COMM_SELF, PETSC_ERR_PLIB, "no binary header in %s", src);
  PetscCall(PetscArraycpy(buf, data, len));
  i32 = 0x01000000;
  memcpy(buf + off, &i32, 4);
  PetscCall(WriteFile(path, buf, len));
  PetscCall(ExpectFailure("binary byte order", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", "byte order"));
  PetscCall(PetscArraycpy(buf, data, len));
  memcpy(buf + off - 2, "4", 1);
  PetscCall(WriteFile(path, buf, len));
  PetscCall(ExpectFailure("binary data size 4", path, PETSC_ERR_FILE_UNEXPECTED, "line 2", "data size"));

  /* $Nodes header: numEntityBlocks numNodes minTag maxTag (size_t) */
  off = FindOffset(data, len, "$Nodes\n");
  PetscCheck(off, PETSC_COMM_SELF, PETSC_ERR_PLIB, "no $Nodes in %s", src);
  PetscCall(PetscArraycpy(buf, data, len));
  u = 1ULL << 40;
  memcpy(buf + off + 8, &u, 8);
  PetscCall(WriteFile(path, buf, len));
  PetscCall(ExpectFailure("binary huge node count", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", "number of nodes"));
  PetscCall(PetscArraycpy(buf, data, len));
  u = ~0ULL;
  memcpy(buf + off, &u, 8);
  PetscCall(WriteFile(path, buf, len));
  PetscCall(ExpectFailure("binary size_t overflow", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", NULL));
  /* first block: dim, tag, parametric (int), count (size_t), tags, then x y z of node 1 */
  PetscCall(PetscArraycpy(buf, data, len));
  memcpy(&u, data + off + 32 + 12, 8);
  PetscCheck(u >= 1 && u < 100, PETSC_COMM_SELF, PETSC_ERR_PLIB, "unexpected first node block in %s", src);
  memcpy(buf + off + 32 + 20 + 8 * u, &nan_value, 8);
  PetscCall(WriteFile(path, buf, len));
  PetscCall(ExpectFailure("binary NaN coordinate", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", "non-finite"));
  PetscCall(PetscArraycpy(buf, data, len));
  i32 = 7;
  memcpy(buf + off + 32 + 8, &i32, 4);
  PetscCall(WriteFile(path, buf, len));
  PetscCall(ExpectFailure("binary parametric flag", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", "parametric"));

  /* $Elements: header (4 size_t), then block dim, tag, type (int), count, element tag, nodes */
  off = FindOffset(data, len, "$Elements\n");
  PetscCheck(off, PETSC_COMM_SELF, PETSC_ERR_PLIB, "no $Elements in %s", src);
  {
    /* find the first 3D block */
    size_t p = off + 32;
    for (;;) {
      int32_t dim, type;
      memcpy(&dim, data + p, 4);
      memcpy(&type, data + p + 8, 4);
      memcpy(&u, data + p + 12, 8);
      if (dim == 3) break;
      p += 20 + 8 * u * (type == 15 ? 2 : type == 1 ? 3 : type == 2 ? 4 : 5);
      PetscCheck(p < len, PETSC_COMM_SELF, PETSC_ERR_PLIB, "no 3D block in %s", src);
    }
    PetscCall(PetscArraycpy(buf, data, len));
    i32 = 7;
    memcpy(buf + p + 8, &i32, 4);
    PetscCall(WriteFile(path, buf, len));
    PetscCall(ExpectFailure("binary pyramid", path, PETSC_ERR_USER_INPUT, "byte offset", "pyramid"));
    PetscCall(PetscArraycpy(buf, data, len));
    u = 123456789;
    memcpy(buf + p + 20 + 8, &u, 8);
    PetscCall(WriteFile(path, buf, len));
    PetscCall(ExpectFailure("binary missing node", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", "123456789"));
    PetscCall(PetscArraycpy(buf, data, len));
    u = 1000000;
    memcpy(buf + p + 12, &u, 8);
    PetscCall(WriteFile(path, buf, len));
    PetscCall(ExpectFailure("binary element block count", path, PETSC_ERR_FILE_UNEXPECTED, "byte offset", NULL));
  }
  PetscCall(TestTruncations("mixed_small_bin", data, len, 1, "byte offset"));
  PetscCall(TestFuzz("mixed_small_bin", data, len, 400, PETSC_FALSE));
  unlink(path);
  PetscCall(PetscFree(buf));
  PetscCall(PetscFree(data));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestMalformedFiles(void)
{
  char   path[PETSC_MAX_PATH_LEN], *data;
  size_t len;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/does_not_exist.msh", tmp_dir));
  PetscCall(ExpectFailure("missing file", path, PETSC_ERR_FILE_OPEN, NULL, "cannot open"));
  PetscCall(ExpectFailure("directory", tmp_dir, PETSC_ERR_FILE_OPEN, NULL, NULL));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/empty.msh", tmp_dir));
  PetscCall(WriteFile(path, "", 0));
  PetscCall(ExpectFailure("empty file", path, PETSC_ERR_FILE_UNEXPECTED, NULL, "empty"));
  PetscCall(WriteFile(path, "\n  \n", 4));
  PetscCall(ExpectFailure("blank file", path, PETSC_ERR_FILE_UNEXPECTED, NULL, "empty"));
  unlink(path);

  PetscCall(TestTruncations("hand", hand_mesh, strlen(hand_mesh), 1, "line "));
  PetscCall(TestFuzz("hand", hand_mesh, strlen(hand_mesh), 400, PETSC_TRUE));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/mixed_small.msh", meshes_dir));
  PetscCall(ReadWholeFile(path, &data, &len));
  PetscCall(TestTruncations("mixed_small", data, len, 7, "line "));
  PetscCall(TestFuzz("mixed_small", data, len, 300, PETSC_TRUE));
  PetscCall(PetscFree(data));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  const char *dir;
  PetscReal   cube[3] = {1, 1, 1}, bar[3] = {1.0, 0.1, 0.05};

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Tests of the Gmsh MSH 4.1 reader"));
  dir = getenv("FLEXCMS_MESHES");
  PetscCheck(dir, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "set FLEXCMS_MESHES to the meshes directory");
  PetscCall(PetscStrncpy(meshes_dir, dir, sizeof(meshes_dir)));
  PetscCall(PetscStrncpy(tmp_dir, "/tmp/test_gmsh_XXXXXX", sizeof(tmp_dir)));
  PetscCheck(mkdtemp(tmp_dir), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot create a temporary directory");

  PetscCall(TestCantilever());
  PetscCall(TestCubeHex20());
  PetscCall(TestFV52());
  PetscCall(TestTetMesh("cube_tet10.msh", CMS_ELEM_TET10, cube, "cube", "xmin", "xmax", 200, 3000));
  PetscCall(TestTetMesh("bar_tet10.msh", CMS_ELEM_TET10, bar, "bar", "end_a", "end_b", 1000, 7000));
  PetscCall(TestTetMesh("tet4_small.msh", CMS_ELEM_TET4, cube, "cube", "xmin", NULL, 8, 200));
  PetscCall(TestMixed());
  PetscCall(TestAsciiBinary("cube_tet10.msh", "cube_tet10_bin.msh"));
  PetscCall(TestAsciiBinary("mixed_small.msh", "mixed_small_bin.msh"));
  PetscCall(TestAsciiBinary("tet4_small.msh", "tet4_small_bin.msh"));
  PetscCall(TestHandMesh());
  PetscCall(TestMalformedAscii());
  PetscCall(TestMalformedFiles());
  PetscCall(TestMalformedBinary());

  rmdir(tmp_dir);
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "test_gmsh: %d checks, %d failures, %" PetscInt_FMT " malformed files rejected\n", n_checks, n_fails, n_bad));
  PetscCall(PetscFinalize());
  return n_fails ? 1 : 0;
}
