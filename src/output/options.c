/* What is written, from the options; the paths are checked before any work, so that a run does
   not compute for minutes and then fail to write. */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include "outputimpl.h"

/* The directory of path (".", "/" or its part before the last '/'). */
static PetscErrorCode DirName(const char path[], char dir[], size_t len)
{
  char *slash;

  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(dir, path, len));
  slash = strrchr(dir, '/');
  if (slash) *slash = 0;
  else PetscCall(PetscStrncpy(dir, ".", len));
  if (!dir[0]) PetscCall(PetscStrncpy(dir, "/", len));
  PetscFunctionReturn(0);
}

static const char *FileKind(mode_t m)
{
  return S_ISCHR(m) ? "a character device" : S_ISBLK(m) ? "a block device" : S_ISFIFO(m) ? "a FIFO" : S_ISSOCK(m) ? "a socket" : "not a regular file";
}

/* The directory accepts a new file. access(W_OK) is no proof: root passes it on /proc and /sys,
   where nothing can be created, and a regular file named as the directory passes it too; so the
   temporary file this run will use is created and removed at once (the ending signals held off
   meanwhile; one left by SIGKILL is a stale temporary file, which the next run removes). */
static PetscErrorCode CheckCreate(MPI_Comm comm, const char opt[], const char path[], const char dir[])
{
  char        tmp[PETSC_MAX_PATH_LEN + 96];
  sigset_t    block, old;
  int         fd, err = 0;
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  /* on rank 0 only, the others waiting for its outcome: a rank that fails a later check ends the
     job (MPI_Abort kills the others), which must not meet a rank between create and remove */
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    CmsTempName(path, tmp, sizeof(tmp));
    sigfillset(&block);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) err = errno;
    else {
      close(fd);
      unlink(tmp);
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err || err == EEXIST, comm, PETSC_ERR_USER_INPUT, "%s %s: cannot create a file in directory %s (%s)", opt, path, dir, strerror(err));
  PetscFunctionReturn(0);
}

/* A file to be written: its directory exists and is writable; the name is not a directory; what
   is there now, which the atomic rename replaces, is a regular file and none of the run's inputs. */
static PetscErrorCode CheckFilePath(MPI_Comm comm, const char opt[], const char path[], const CmsFileList *inputs)
{
  char        dir[PETSC_MAX_PATH_LEN];
  struct stat st;
  PetscInt    same = -1;

  PetscFunctionBeginUser;
  {
    /* the temporary file "<path>.tmp.<host>.<pid>" and MPI-IO's ".locktest.<rank>" beside it must
       fit in a path and in a file name (NAME_MAX, 255 on Linux) */
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    const size_t extra = 5 + 64 + 1 + 10 + 10 + 6;

    PetscCheck(strlen(path) + extra < PETSC_MAX_PATH_LEN, comm, PETSC_ERR_USER_INPUT, "%s: the path has %zu characters; with its temporary suffix it must stay below %d", opt, strlen(path), (int)(PETSC_MAX_PATH_LEN - extra));
    PetscCheck(strlen(base) + extra <= 255, comm, PETSC_ERR_USER_INPUT, "%s %.40s...: the file name has %zu characters; with its temporary suffix it must stay within 255 (at most %d)", opt, base, strlen(base), (int)(255 - extra));
  }
  PetscCheck(stat(path, &st) != 0 || !S_ISDIR(st.st_mode), comm, PETSC_ERR_USER_INPUT, "%s %s is a directory: give a file name, e.g. %s/result.h5", opt, path, path);
  PetscCheck(stat(path, &st) != 0 || S_ISREG(st.st_mode), comm, PETSC_ERR_USER_INPUT, "%s %s is %s: flexcms replaces the file it writes, so it writes regular files only", opt, path, FileKind(st.st_mode));
  if (inputs) PetscCall(CmsFileListFind(inputs, path, &same));
  PetscCheck(same < 0, comm, PETSC_ERR_USER_INPUT, "%s %s is the same file as the input %s %s: flexcms would replace it; give another name", opt, path, inputs->opt[same], inputs->path[same]);
  PetscCall(DirName(path, dir, sizeof(dir)));
  PetscCheck(access(dir, W_OK) == 0, comm, PETSC_ERR_USER_INPUT, "%s %s: directory %s does not exist or is not writable", opt, path, dir);
  PetscCheck(stat(dir, &st) == 0 && S_ISDIR(st.st_mode), comm, PETSC_ERR_USER_INPUT, "%s %s: %s is not a directory", opt, path, dir);
  PetscCall(CheckCreate(comm, opt, path, dir));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsOutputSetFromOptions(MPI_Comm comm, CmsBody body, CmsOutputOptions *o)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof(*o)));
  o->shapes = PETSC_TRUE;
  PetscOptionsBegin(comm, NULL, "flexcms output", NULL);
  PetscCall(PetscOptionsString("-output", "Result file (HDF5), written atomically", NULL, o->path, o->path, sizeof(o->path), NULL));
  PetscCall(PetscOptionsBool("-output_shapes", "Write the mode shapes /modes/shapes (false: modal matrices, invariants and mesh only)", NULL, o->shapes, &o->shapes, NULL));
  PetscCall(PetscOptionsBool("-output_xdmf", "Also write <output>.xmf (XDMF) so ParaView opens the mesh and every mode shape", NULL, o->xdmf, &o->xdmf, NULL));
  PetscCall(PetscOptionsString("-output_mbdyn", "Also write MBDyn's modal-element FEM file", NULL, o->mbdyn_path, o->mbdyn_path, sizeof(o->mbdyn_path), &o->mbdyn));
  PetscCall(PetscOptionsString("-write_matrices", "Directory for the assembled K, M (PETSc binary) and the DOF map", NULL, o->matrices_dir, o->matrices_dir, sizeof(o->matrices_dir), &o->matrices));
  PetscCall(PetscOptionsString("-write_reduced", "Directory for Khat, Mhat, Q and the final basis (PETSc binary, reduced.petsc)", NULL, o->reduced_dir, o->reduced_dir, sizeof(o->reduced_dir), &o->reduced));
  PetscOptionsEnd();
  PetscCheck(!o->mbdyn || o->mbdyn_path[0], comm, PETSC_ERR_USER_INPUT, "-output_mbdyn needs a file name");
  PetscCheck(!o->mbdyn || o->shapes, comm, PETSC_ERR_USER_INPUT, "-output_mbdyn %s needs the mode shapes: drop -output_shapes false", o->mbdyn_path);
  if (body) {
    PetscBool stress, strain;
    PetscCall(CmsBodyGetStressOptions(body, &stress, &strain));
    PetscCheck(o->shapes || !(stress || strain), comm, PETSC_ERR_USER_INPUT, "%s with -output_shapes false: the modal stresses and strains go with the mode shapes whose coordinates they superpose with; drop -output_shapes false or %s", stress ? "-output_stress" : "-output_strain", stress ? "-output_stress" : "-output_strain");
    PetscCall(CmsBodySetTopology(body, o->xdmf));
    if (o->mbdyn) { /* record group 12 (rigid-body inertia) needs I1, I2, I7 */
      const PetscInt need[3] = {1, 2, 7};
      PetscCall(CmsBodyRequireInvariants(body, 3, need));
    }
  }
  PetscFunctionReturn(0);
}

/* The paths of what will be written, before any work. */
PetscErrorCode CmsOutputCheckPaths(MPI_Comm comm, const CmsOutputOptions *o, const CmsFileList *inputs)
{
  PetscFunctionBeginUser;
  PetscCheck(o->path[0], comm, PETSC_ERR_USER_INPUT, "no result file: give -output file.h5");
  PetscCall(CheckFilePath(comm, "-output", o->path, inputs));
  if (o->xdmf) {
    char xmf[PETSC_MAX_PATH_LEN + 8];
    CmsXdmfPath(o->path, xmf, sizeof(xmf)); /* the file the export writes */
    PetscCall(CheckFilePath(comm, "-output_xdmf", xmf, inputs));
  }
  if (o->mbdyn) PetscCall(CheckFilePath(comm, "-output_mbdyn", o->mbdyn_path, inputs));
  PetscCall(CmsOutputRemoveStaleTemps(comm, o->path));
  if (o->xdmf) {
    char xmf[PETSC_MAX_PATH_LEN + 8];
    CmsXdmfPath(o->path, xmf, sizeof(xmf)); /* the file the export writes */
    PetscCall(CmsOutputRemoveStaleTemps(comm, xmf));
  }
  if (o->mbdyn) PetscCall(CmsOutputRemoveStaleTemps(comm, o->mbdyn_path));
  PetscFunctionReturn(0);
}

/* The exports that need node positions, against a model that may have none (-matrices with a DOF
   map without x, y, z), before any work. */
PetscErrorCode CmsOutputCheckModel(MPI_Comm comm, const CmsOutputOptions *o, CmsModel model)
{
  CmsModelInfo info;

  PetscFunctionBeginUser;
  PetscCall(CmsModelGetInfo(model, &info));
  if (info.coordinates) PetscFunctionReturn(0);
  PetscCheck(!o->xdmf, comm, PETSC_ERR_USER_INPUT, "-output_xdmf needs node positions: the DOF map of the -matrices model %s; give a map with x, y, z columns (-matrices_dofmap) or drop -output_xdmf", info.components ? "has no x, y, z columns" : "is missing");
  PetscCheck(!o->mbdyn, comm, PETSC_ERR_USER_INPUT, "-output_mbdyn %s needs node positions (and I1, I2, I7): the DOF map of the -matrices model %s; give a map with x, y, z columns (-matrices_dofmap) or drop -output_mbdyn", o->mbdyn_path, info.components ? "has no x, y, z columns" : "is missing");
  PetscFunctionReturn(0);
}

/* A model for a multibody code must not carry rigid motion in its modal coordinates: the code
   supplies it (MBDyn's modal node), and a rigid motion among the modes makes the exported modal
   stiffness singular. The orthonormalized basis (the default) identifies the rigid modes and
   leaves them out; a raw basis (-cms_orthonormalize false) keeps them inside its constraint,
   attachment or rigid vectors. Refused, exit 2: before the assembly when the options decide it
   (a part without any fixed DOF spans its 6 rigid motions), after the reduction otherwise (the
   rigid motions counted in the raw basis, e.g. a part held in fewer than 6 directions). */
PetscErrorCode CmsOutputCheckBasis(MPI_Comm comm, const CmsOutputOptions *o, CmsModel model, CmsReduction red)
{
  PetscBool         ortho;
  CmsReductionModes md;
  CmsModelEquations eqs;
  const char       *fix = "drop -cms_orthonormalize false: the default orthonormalized basis identifies the rigid-body modes and leaves them out of the export";

  PetscFunctionBeginUser;
  if (!o->mbdyn) PetscFunctionReturn(0);
  PetscCall(CmsReductionGetOrthonormalize(red, &ortho));
  if (ortho) PetscFunctionReturn(0);
  PetscCall(CmsReductionGetModes(red, &md));
  if (!md.nf) {
    PetscCall(CmsModelGetEquations(model, &eqs));
    PetscCheck(eqs.nfixed_global > 0, comm, PETSC_ERR_USER_INPUT, "-output_mbdyn %s with -cms_orthonormalize false: the part has no fixed DOF, so the raw basis contains its 6 rigid-body motions and the exported modal stiffness would be singular (MBDyn supplies the rigid motion itself); %s", o->mbdyn_path, fix);
  } else PetscCheck(md.nrigid_span == 0, comm, PETSC_ERR_USER_INPUT, "-output_mbdyn %s with -cms_orthonormalize false: the raw basis contains %" PetscInt_FMT " rigid-body motion(s) (zero eigenvalues of its reduced stiffness and mass), so the exported modal stiffness would be singular (MBDyn supplies the rigid motion itself); %s", o->mbdyn_path, md.nrigid_span, fix);
  PetscFunctionReturn(0);
}
