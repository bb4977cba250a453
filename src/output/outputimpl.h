#pragma once
/* Private to the output layer: what the writers read (views of the model, the reduction and the
   body, the stage log), and the atomic text files of the exports. */
#include "cms_output.h"

typedef struct {
  MPI_Comm                comm;
  const CmsOutputOptions *opts;
  CmsModelNodes           nodes;
  CmsModelEquations       eqs;
  CmsModelElements        el;
  CmsModelParts           parts;
  CmsModelInfo            info;
  Mat                     K, M;
  CmsReductionRaw         raw;
  CmsReductionModes       modes;
  CmsReductionInfo        rinfo;
  CmsBodyNodes            sel;
  CmsBodyInvariants       inv;
  CmsBodyEffectiveMass    em; /* src/output/participation.c */
  CmsBodyFlexibility      fl;
  CmsBodyStresses         stress;
  CmsStageTimes           stages;
  PetscLogDouble          t_total;
} CmsWriter;

/* The views, read once before writing (collective: the stage log's flags are combined). */
PetscErrorCode CmsWriterGet(const CmsOutputOptions *opts, CmsModel model, CmsReduction red, CmsBody body, PetscLogDouble t_total, CmsWriter *W);

/* /effective_mass and /flexibility, and their part of the summary (src/output/participation.c). */
PetscErrorCode CmsParticipationWrite(CmsH5 h5, const CmsWriter *W);
PetscErrorCode CmsParticipationSummary(const CmsWriter *W);

/* The XDMF sidecar of a result file: "out.h5" -> "out.xmf" (src/output/xdmf.c). */
void CmsXdmfPath(const char h5path[], char out[], size_t len);

/* Register (tmp) or clear (NULL) the temporary file of an export, so that CmsH5AbortAll() (the
   signal handler, main's error path) removes it too (src/output/h5io.c). */
void CmsH5RegisterTextTemp(const char tmp[]);

/* A text file written atomically by rank 0 (src/output/textfile.c): Open and Commit on rank 0
   only (errors recorded in err), then Status on every rank (NULL on the others). */
typedef struct {
  FILE *fp;
  char  path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN + 32];
  int   err; /* errno of the first failure */
} CmsTextFile;
void           CmsTextFileOpen(CmsTextFile *t, const char path[]);
void           CmsTextFileCommit(CmsTextFile *t);
PetscErrorCode CmsTextFileStatus(MPI_Comm comm, const CmsTextFile *t, const char what[], const char path[]);

/* /modes/stress, /modes/strain, /modes/von_mises (src/output/stress.c). */
PetscErrorCode CmsStressWrite(CmsH5 h5, const CmsWriter *W);
PetscErrorCode CmsStressSummary(const CmsWriter *W);

/* Exports (rank 0 writes, errors collective), each atomically: temp file + rename. */
PetscErrorCode CmsXdmfWrite(const CmsWriter *W, const char h5path[]);
PetscErrorCode CmsMbdynWrite(const CmsWriter *W, const PetscReal *shapes, const char path[]);
