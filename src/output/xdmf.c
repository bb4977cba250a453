/* The XDMF sidecar (-output_xdmf): <output>.xmf referencing the mesh and the mode shapes in the
   result file, so ParaView opens them. */
#include "outputimpl.h"

static const char *BaseName(const char path[])
{
  const char *s = strrchr(path, '/');
  return s ? s + 1 : path;
}

/* <output>.xmf: "out.h5" -> "out.xmf" (a trailing .h5 or .hdf5 replaced), anything else + ".xmf". */
void CmsXdmfPath(const char h5path[], char out[], size_t len)
{
  size_t n = strlen(h5path);
  if (n > 3 && !strcmp(h5path + n - 3, ".h5")) n -= 3;
  else if (n > 5 && !strcmp(h5path + n - 5, ".hdf5")) n -= 5;
  snprintf(out, len, "%.*s.xmf", (int)n, h5path);
}

PetscErrorCode CmsXdmfWrite(const CmsWriter *W, const char h5path[])
{
  PetscMPIInt rank;
  CmsTextFile t;
  char        xmf[PETSC_MAX_PATH_LEN];
  PetscInt    nn = W->sel.nkeep_global, nf = W->opts->shapes ? W->modes.nf : 0; /* no shapes written: the mesh only */

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(W->comm, &rank));
  CmsXdmfPath(h5path, xmf, sizeof(xmf));
  if (rank == 0) {
    const char *h5 = BaseName(h5path);
    CmsTextFileOpen(&t, xmf);
    if (t.fp) {
      FILE *f = t.fp;
      fprintf(f, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
      fprintf(f, "<!-- flexcms %s: mesh and mode shapes of %s (one Vector attribute per mode: the node translations) -->\n", FLEXCMS_VERSION, h5);
      PetscInt ntypes = 0;
      for (PetscInt ty = 0; ty < CMS_TOPO_NTYPES; ty++) ntypes += W->sel.ntopo[ty] > 0;
      /* one element type: a single uniform grid (the widest reader support); several: a spatial collection */
      fprintf(f, "<Xdmf Version=\"3.0\">\n  <Domain>\n");
      if (ntypes > 1) fprintf(f, "    <Grid Name=\"flexcms\" GridType=\"Collection\" CollectionType=\"Spatial\">\n");
      for (PetscInt ty = 0; ty < CMS_TOPO_NTYPES; ty++) {
        PetscInt    ne = W->sel.ntopo[ty], nen = CmsTopoNodes[ty];
        const char *in = ntypes > 1 ? "      " : "    ";
        if (!ne) continue;
        fprintf(f, "%s<Grid Name=\"%s\" GridType=\"Uniform\">\n", in, CmsTopoNames[ty]);
        fprintf(f, "%s  <Topology TopologyType=\"%s\" NumberOfElements=\"%" PetscInt_FMT "\"%s>\n", in, CmsTopoXdmf[ty], ne, ty == CMS_TOPO_BEAM2 ? " NodesPerElement=\"2\"" : ty == CMS_TOPO_VERTEX ? " NodesPerElement=\"1\"" : "");
        fprintf(f, "%s    <DataItem Dimensions=\"%" PetscInt_FMT " %" PetscInt_FMT "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">%s:/mesh/topology/%s</DataItem>\n", in, ne, nen, h5, CmsTopoNames[ty]);
        fprintf(f, "%s  </Topology>\n%s  <Geometry GeometryType=\"XYZ\">\n", in, in);
        fprintf(f, "%s    <DataItem Dimensions=\"%" PetscInt_FMT " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/mesh/coordinates</DataItem>\n", in, nn, h5);
        fprintf(f, "%s  </Geometry>\n", in);
        fprintf(f, "%s  <Attribute Name=\"node_id\" AttributeType=\"Scalar\" Center=\"Node\">\n", in);
        fprintf(f, "%s    <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">%s:/mesh/node_ids</DataItem>\n", in, nn, h5);
        fprintf(f, "%s  </Attribute>\n", in);
        for (PetscInt j = 0; j < nf; j++) {
          PetscReal fr = W->modes.frequency[j];
          fprintf(f, "%s  <Attribute Name=\"mode_%03d_%.6gHz\" AttributeType=\"Vector\" Center=\"Node\">\n", in, (int)(j + 1), (double)fr);
          fprintf(f, "%s    <DataItem Dimensions=\"%" PetscInt_FMT " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/modes/translations/mode_%03d</DataItem>\n", in, nn, h5, (int)(j + 1));
          fprintf(f, "%s  </Attribute>\n", in);
        }
        if (W->stress.stress) /* the von Mises equivalent of each mode with stresses */
          for (PetscInt j = 0; j < W->stress.nm; j++) {
            PetscInt k = W->stress.modes[j];
            fprintf(f, "%s  <Attribute Name=\"von_mises_%03d_%.6gHz\" AttributeType=\"Scalar\" Center=\"Node\">\n", in, (int)(k + 1), (double)W->modes.frequency[k]);
            fprintf(f, "%s    <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Float\" Precision=\"%d\" Format=\"HDF\">%s:/modes/von_mises/mode_%03d</DataItem>\n", in, nn, W->stress.single ? 4 : 8, h5, (int)(k + 1));
            fprintf(f, "%s  </Attribute>\n", in);
          }
        fprintf(f, "%s</Grid>\n", in);
      }
      if (ntypes > 1) fprintf(f, "    </Grid>\n");
      fprintf(f, "  </Domain>\n</Xdmf>\n");
    }
    CmsTextFileCommit(&t);
  }
  PetscCall(CmsTextFileStatus(W->comm, rank == 0 ? &t : NULL, "XDMF", xmf));
  PetscFunctionReturn(0);
}

