/* Parallel HDF5 writing layer: collective MPI-IO writes into a temporary file that only
   CmsH5Commit() renames onto the final path (see include/cms_h5.h). */
#define _POSIX_C_SOURCE 200809L /* fsync, O_DIRECTORY */
#include "cms_h5.h"
#include "cms_compat.h"

#include <hdf5.h>

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define CMS_H5_MAX_OPEN  32  /* handles open at the same time in one process */
#define CMS_H5_MAX_DIMS  3
#define CMS_H5_MAX_AGREE 8   /* values h5_sync() can compare across ranks */
#define CMS_H5_MSG_LEN   (PETSC_MAX_PATH_LEN + 512)

struct _n_CmsH5 {
  MPI_Comm    comm; /* PETSc inner communicator (PetscCommDuplicate) */
  PetscMPIInt rank, size;
  hid_t       file;
  int         slot;   /* index in the temporary-file registry */
  PetscBool   failed; /* a step failed: the file is abandoned, not closed */
  char        path[PETSC_MAX_PATH_LEN];
  char        tmp[PETSC_MAX_PATH_LEN];
};

/* Temporary files of the open handles, for CmsH5AbortAll(). A slot's path is written before
   the slot is marked used, so a signal handler only ever sees complete paths. */
static char                  registry_tmp[CMS_H5_MAX_OPEN][PETSC_MAX_PATH_LEN];
/* MPI-IO (ROMIO) probes file locking with "<file>.locktest.<rank>" while opening: an interrupt
   at that moment would leave it behind, so it is removed with the temporary file */
static char                  registry_lock[CMS_H5_MAX_OPEN][PETSC_MAX_PATH_LEN + 32];
static volatile sig_atomic_t registry_used[CMS_H5_MAX_OPEN];
/* The temporary file of an export being written on this rank (src/output/export.c), or none. */
static char                  registry_text[PETSC_MAX_PATH_LEN + 32];
static volatile sig_atomic_t registry_text_used;
static PetscBool             h5_abandoned = PETSC_FALSE;

PetscBool CmsH5Abandoned(void)
{
  return h5_abandoned;
}

void CmsH5RegisterTextTemp(const char tmp[])
{
  registry_text_used = 0;
  if (!tmp) return;
  snprintf(registry_text, sizeof(registry_text), "%s", tmp);
  registry_text_used = 1;
}

/* Outcome of one step on this rank: code 0, or the first error and its message. */
typedef struct {
  PetscErrorCode code;
  char           msg[CMS_H5_MSG_LEN];
} H5Status;

static void h5_fail(H5Status *st, PetscErrorCode code, const char fmt[], ...) PETSC_ATTRIBUTE_FORMAT(3, 4);
static void h5_fail(H5Status *st, PetscErrorCode code, const char fmt[], ...)
{
  va_list ap;

  if (st->code) return; /* keep the first failure */
  st->code = code;
  va_start(ap, fmt);
  vsnprintf(st->msg, sizeof(st->msg), fmt, ap);
  va_end(ap);
}

/* The innermost (root-cause) description on HDF5's error stack. */
static herr_t h5_error_walk(unsigned n, const H5E_error2_t *err, void *ctx)
{
  (void)n;
  if (err->desc && err->desc[0]) snprintf((char *)ctx, 256, "%s", err->desc);
  return 0;
}

static void h5_fail_hdf5(H5Status *st, const char call[])
{
  char detail[256] = "no HDF5 error message";

  (void)H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, h5_error_walk, detail);
  h5_fail(st, PETSC_ERR_FILE_WRITE, "%s failed (%s)", call, detail);
}

/* Run an HDF5 call unless this step already failed; a negative return records the failure.
   Later calls of the step are skipped, so the code stays straight-line with one clean-up. */
#define H5CHK(st, call, expr) \
  do { \
    if (!(st)->code && (expr) < 0) h5_fail_hdf5(st, call); \
  } while (0)

static void h5_close_id(hid_t *id, herr_t (*close_fn)(hid_t))
{
  if (*id >= 0) (void)close_fn(*id);
  *id = H5I_INVALID_HID;
}

/* Make a step's outcome collective: if it failed on any rank, every rank gets the code and
   message of the lowest failing rank; values in agree[] that differ across ranks are an error
   too. Every rank then raises (or not) the same error. */
static PetscErrorCode h5_sync(CmsH5 h5, H5Status *st, PetscInt nagree, const PetscInt64 agree[])
{
  PetscInt64 buf[1 + 2 * CMS_H5_MAX_AGREE];

  PetscFunctionBeginUser;
  PetscCheck(nagree <= CMS_H5_MAX_AGREE, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Too many values to compare");
  buf[0] = st->code ? h5->size - h5->rank : 0;
  for (PetscInt i = 0; i < nagree; i++) {
    buf[1 + i]          = agree[i];
    buf[1 + nagree + i] = -agree[i];
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, buf, (PetscMPIInt)(1 + 2 * nagree), MPIU_INT64, MPI_MAX, h5->comm));
  if (buf[0]) {
    PetscMPIInt root = (PetscMPIInt)(h5->size - buf[0]);

    h5->failed = PETSC_TRUE;
    PetscCallMPI(MPI_Bcast(&st->code, 1, MPI_INT, root, h5->comm));
    PetscCallMPI(MPI_Bcast(st->msg, (PetscMPIInt)sizeof(st->msg), MPI_CHAR, root, h5->comm));
    if (root != h5->rank) {
      size_t len = strlen(st->msg);

      snprintf(st->msg + len, sizeof(st->msg) - len, " [on rank %d]", (int)root);
    }
  } else {
    for (PetscInt i = 0; i < nagree; i++)
      if (buf[1 + i] != -buf[1 + nagree + i]) h5_fail(st, PETSC_ERR_ARG_INCOMP, "the shape or size differs across ranks");
  }
  PetscFunctionReturn(0);
}

#define H5RAISE(h5, st, kind, name) \
  PetscCheck(!(st).code, (h5)->comm, (st).code, "Cannot write %s %s in HDF5 file %s: %s", kind, name, (h5)->path, (st).msg)

/* The directory part of path ("." when there is none). */
static void h5_dirname(const char path[], char dir[], size_t len)
{
  const char *slash = strrchr(path, '/');

  if (!slash) snprintf(dir, len, ".");
  else if (slash == path) snprintf(dir, len, "/");
  else snprintf(dir, len, "%.*s", (int)(slash - path), path);
}

/* errno explaining why the file path cannot be created in its directory dir, 0 if it can. */
static int h5_check_dir(const char path[], const char dir[])
{
  const char *slash = strrchr(path, '/');
  struct stat sb;

  if (!path[0]) return ENOENT;
  if (slash && !slash[1]) return EISDIR; /* trailing '/': names a directory */
  if (stat(dir, &sb)) return errno;
  if (!S_ISDIR(sb.st_mode)) return ENOTDIR;
  if (access(dir, W_OK | X_OK)) return errno;
  if (!stat(path, &sb) && S_ISDIR(sb.st_mode)) return EISDIR;
  return 0;
}

/* Flush a file (or directory) to disk; returns errno or 0. */
static int h5_fsync_path(const char path[], int flags)
{
  int fd = open(path, flags), err = 0;

  if (fd < 0) return errno;
  if (fsync(fd)) err = errno;
  if (close(fd) && !err) err = errno;
  return err;
}

/* Close the file (HDF5 errors ignored), unregister and free the handle. A file whose write failed
   (a full disk, a quota) is abandoned instead: closing it flushes HDF5's metadata cache, whose
   collective writes fail differently on different ranks and leave some of them waiting for the
   others; its temporary name is already removed, and the process is about to end. */
static PetscErrorCode h5_destroy(CmsH5 *h5)
{
  CmsH5 h = *h5;

  PetscFunctionBeginUser;
  if (!h->failed) h5_close_id(&h->file, H5Fclose);
  else h5_abandoned = PETSC_TRUE;
  if (h->slot >= 0) registry_used[h->slot] = 0;
  PetscCall(PetscCommDestroy(&h->comm));
  PetscCall(PetscFree(*h5));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5Create(MPI_Comm comm, const char path[], CmsH5 *h5)
{
  CmsH5       h;
  H5Status    st = {0};
  hid_t       fapl = H5I_INVALID_HID;
  char        dir[PETSC_MAX_PATH_LEN];
  PetscInt64  info[2] = {0, 0}; /* errno of the directory check, unused */
  char        tmpname[PETSC_MAX_PATH_LEN] = "";
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCheck(path && h5, comm, PETSC_ERR_ARG_NULL, "CmsH5Create: null path or handle");
  *h5 = NULL;
  PetscCheck(strlen(path) + 32 < PETSC_MAX_PATH_LEN, comm, PETSC_ERR_ARG_SIZ, "Cannot create HDF5 file %s: path too long", path);
  /* No HDF5 clean-up at exit: it would run after MPI_Finalize and close an abandoned file with
     MPI calls (a crash at the end of a failed run); every file is closed by Commit. */
  {
    static PetscBool once = PETSC_FALSE;
    if (!once) (void)H5dont_atexit();
    once = PETSC_TRUE;
  }
  /* HDF5 would print its error stack on stderr; the errors below say what failed. */
  PetscCheck(H5Eset_auto2(H5E_DEFAULT, NULL, NULL) >= 0, comm, PETSC_ERR_LIB, "Cannot create HDF5 file %s: H5Eset_auto2 failed", path);

  /* Rank 0 checks the directory and names the temporary file after its host and pid. */
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  h5_dirname(path, dir, sizeof(dir));
  if (rank == 0) {
    info[0] = h5_check_dir(path, dir);
    info[1] = 0;
    CmsTempName(path, tmpname, sizeof(tmpname));
  }
  PetscCallMPI(MPI_Bcast(info, 2, MPIU_INT64, 0, comm));
  PetscCallMPI(MPI_Bcast(tmpname, sizeof(tmpname), MPI_CHAR, 0, comm));
  PetscCheck(!info[0], comm, PETSC_ERR_FILE_OPEN, "Cannot create HDF5 file %s (directory %s): %s", path, dir, strerror((int)info[0]));

  PetscCall(PetscNew(&h));
  h->file = H5I_INVALID_HID;
  h->slot = -1;
  PetscCall(PetscCommDuplicate(comm, &h->comm, NULL));
  PetscCallMPI(MPI_Comm_rank(h->comm, &h->rank));
  PetscCallMPI(MPI_Comm_size(h->comm, &h->size));
  PetscCall(PetscStrncpy(h->path, path, sizeof(h->path)));
  PetscCall(PetscStrncpy(h->tmp, tmpname, sizeof(h->tmp)));

  for (int i = 0; i < CMS_H5_MAX_OPEN && h->slot < 0; i++) {
    if (registry_used[i]) continue;
    memcpy(registry_tmp[i], h->tmp, sizeof(h->tmp));
    snprintf(registry_lock[i], sizeof(registry_lock[i]), "%s.locktest.%d", h->tmp, (int)h->rank);
    registry_used[i] = 1;
    h->slot          = i;
  }
  if (h->slot < 0) h5_fail(&st, PETSC_ERR_MEM, "more than %d HDF5 files open at once", CMS_H5_MAX_OPEN);

  H5CHK(&st, "H5Pcreate", fapl = H5Pcreate(H5P_FILE_ACCESS));
  H5CHK(&st, "H5Pset_fapl_mpio", H5Pset_fapl_mpio(fapl, h->comm, MPI_INFO_NULL));
  /* Closing the file also closes objects left open by an error path. */
  H5CHK(&st, "H5Pset_fclose_degree", H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG));
  /* Metadata is read and written collectively: one rank does the I/O, not all of them. */
  H5CHK(&st, "H5Pset_all_coll_metadata_ops", H5Pset_all_coll_metadata_ops(fapl, 1));
  H5CHK(&st, "H5Pset_coll_metadata_write", H5Pset_coll_metadata_write(fapl, 1));
  H5CHK(&st, "H5Fcreate", h->file = H5Fcreate(h->tmp, H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
  h5_close_id(&fapl, H5Pclose);
  PetscCall(h5_sync(h, &st, 0, NULL));
  if (st.code) {
    char tmp[PETSC_MAX_PATH_LEN];

    memcpy(tmp, h->tmp, sizeof(tmp));
    PetscCall(h5_destroy(&h));
    if (rank == 0) (void)unlink(tmp);
    SETERRQ(comm, st.code, "Cannot create HDF5 file %s (as %s): %s", path, tmp, st.msg);
  }
  *h5 = h;
  PetscFunctionReturn(0);
}

static PetscLogEvent CMS_EVENT_H5_WRITE = 0; /* the HDF5 calls of a dataset's write */

/* Write the block start[]..start[]+count[] of the dataset name[gdims] from local, collectively.
   file_type is the stored type, mem_type the type of local. */
static PetscErrorCode h5_write_block(CmsH5 h5, const char name[], hid_t file_type, hid_t mem_type, PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const void *local)
{
  H5Status   st = {0};
  hsize_t    hg[CMS_H5_MAX_DIMS], hs[CMS_H5_MAX_DIMS], hc[CMS_H5_MAX_DIMS], one[CMS_H5_MAX_DIMS] = {1, 1, 1};
  PetscInt64 shape[1 + CMS_H5_MAX_DIMS] = {ndims, 0, 0, 0}, nlocal = 1, ntotal = 1, nsum;
  hid_t      lcpl = H5I_INVALID_HID, dxpl = H5I_INVALID_HID, fspace = H5I_INVALID_HID, mspace = H5I_INVALID_HID, dset = H5I_INVALID_HID;
  char       dummy = 0;

  PetscFunctionBeginUser;
  PetscCheck(h5 && name && gdims && start && count, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Cannot write an HDF5 dataset: null handle, name or dimensions");
  if (ndims < 1 || ndims > CMS_H5_MAX_DIMS) h5_fail(&st, PETSC_ERR_ARG_OUTOFRANGE, "%" PetscInt_FMT " dimensions, not 1 to %d", ndims, CMS_H5_MAX_DIMS);
  for (PetscInt d = 0; !st.code && d < ndims; d++) {
    if (gdims[d] < 0 || start[d] < 0 || count[d] < 0 || start[d] + count[d] > gdims[d])
      h5_fail(&st, PETSC_ERR_ARG_OUTOFRANGE, "block [%" PetscInt_FMT ", %" PetscInt_FMT ") of dimension %" PetscInt_FMT " is outside [0, %" PetscInt_FMT ")", start[d], start[d] + count[d], d, gdims[d]);
    hg[d] = (hsize_t)gdims[d];
    hs[d] = (hsize_t)start[d];
    hc[d] = (hsize_t)count[d];
    shape[1 + d] = gdims[d];
    nlocal *= count[d];
    ntotal *= gdims[d];
  }
  if (!st.code && nlocal && !local) h5_fail(&st, PETSC_ERR_ARG_NULL, "no data for a block of %" PRId64 " values", nlocal);
  PetscCall(h5_sync(h5, &st, 1 + CMS_H5_MAX_DIMS, shape));
  H5RAISE(h5, st, "dataset", name);
  /* The blocks must tile the dataset (an uncovered part would silently read as zeros). */
  PetscCallMPI(MPI_Allreduce(&nlocal, &nsum, 1, MPIU_INT64, MPI_SUM, h5->comm));
  PetscCheck(nsum == ntotal, h5->comm, PETSC_ERR_ARG_SIZ, "Cannot write dataset %s in HDF5 file %s: the ranks' blocks hold %" PRId64 " values, the dataset %" PRId64, name, h5->path, nsum, ntotal);

  if (!CMS_EVENT_H5_WRITE) PetscCall(PetscLogEventRegister("CmsH5Write", PETSC_SMALLEST_CLASSID, &CMS_EVENT_H5_WRITE));
  PetscCall(PetscLogEventBegin(CMS_EVENT_H5_WRITE, 0, 0, 0, 0));
  H5CHK(&st, "H5Pcreate", lcpl = H5Pcreate(H5P_LINK_CREATE));
  H5CHK(&st, "H5Pset_create_intermediate_group", H5Pset_create_intermediate_group(lcpl, 1));
  H5CHK(&st, "H5Screate_simple", fspace = H5Screate_simple((int)ndims, hg, NULL));
  H5CHK(&st, "H5Dcreate2", dset = H5Dcreate2(h5->file, name, file_type, fspace, lcpl, H5P_DEFAULT, H5P_DEFAULT));
  /* A rank with nothing to write still takes part, with empty selections. */
  H5CHK(&st, "H5Screate_simple", mspace = H5Screate_simple((int)ndims, nlocal ? hc : one, NULL));
  if (nlocal) {
    H5CHK(&st, "H5Sselect_hyperslab", H5Sselect_hyperslab(fspace, H5S_SELECT_SET, hs, NULL, hc, NULL));
  } else {
    H5CHK(&st, "H5Sselect_none", H5Sselect_none(fspace));
    H5CHK(&st, "H5Sselect_none", H5Sselect_none(mspace));
  }
  H5CHK(&st, "H5Pcreate", dxpl = H5Pcreate(H5P_DATASET_XFER));
  H5CHK(&st, "H5Pset_dxpl_mpio", H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE));
  /* An empty dataset has no storage to write to (HDF5 1.10 fails on it). */
  if (ntotal) H5CHK(&st, "H5Dwrite", H5Dwrite(dset, mem_type, mspace, fspace, dxpl, nlocal ? local : &dummy));
  h5_close_id(&dset, H5Dclose);
  h5_close_id(&mspace, H5Sclose);
  h5_close_id(&fspace, H5Sclose);
  h5_close_id(&dxpl, H5Pclose);
  h5_close_id(&lcpl, H5Pclose);
  PetscCall(PetscLogEventEnd(CMS_EVENT_H5_WRITE, 0, 0, 0, 0));
  PetscCall(h5_sync(h5, &st, 0, NULL));
  H5RAISE(h5, st, "dataset", name);
  PetscFunctionReturn(0);
}

/* PetscInt values as int64, whatever sizeof(PetscInt). */
static PetscErrorCode h5_int64_copy(PetscInt64 n, const PetscInt v[], PetscInt64 **out)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n > 0 ? n : 1, out));
  for (PetscInt64 i = 0; i < n; i++) (*out)[i] = (PetscInt64)v[i];
  PetscFunctionReturn(0);
}

static PetscInt64 h5_block_size(PetscInt ndims, const PetscInt count[])
{
  PetscInt64 n = 1;

  for (PetscInt d = 0; d < ndims && d < CMS_H5_MAX_DIMS; d++) n *= count[d] > 0 ? count[d] : 0;
  return n;
}

PetscErrorCode CmsH5WriteReal(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const PetscReal local[])
{
  PetscFunctionBeginUser;
  PetscCall(h5_write_block(h5, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ndims, gdims, start, count, local));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5WriteRealSingle(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const PetscReal local[])
{
  PetscInt64 n   = h5_block_size(ndims, count);
  float     *buf = NULL;

  PetscFunctionBeginUser;
  /* converted here, so that HDF5 transfers without a type conversion (which would keep MPI-IO
     from collective writes) */
  if (local) {
    PetscCall(PetscMalloc1((size_t)PetscMax(n, 1), &buf));
    for (PetscInt64 i = 0; i < n; i++) buf[i] = (float)local[i];
  }
  PetscCall(h5_write_block(h5, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, ndims, gdims, start, count, buf));
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5WriteInt(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const PetscInt local[])
{
  PetscInt64 *buf = NULL;

  PetscFunctionBeginUser;
  if (local) PetscCall(h5_int64_copy(h5_block_size(ndims, count), local, &buf));
  PetscCall(h5_write_block(h5, name, H5T_STD_I64LE, H5T_NATIVE_INT64, ndims, gdims, start, count, buf));
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

/* Rank 0 writes the whole array, the other ranks an empty block. */
static void h5_replicated_block(CmsH5 h5, PetscInt ndims, const PetscInt dims[], PetscInt start[], PetscInt count[])
{
  for (PetscInt d = 0; d < ndims && d < CMS_H5_MAX_DIMS; d++) {
    start[d] = 0;
    count[d] = h5->rank == 0 ? dims[d] : 0;
  }
}

PetscErrorCode CmsH5WriteRealReplicated(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt dims[], const PetscReal data[])
{
  PetscInt start[CMS_H5_MAX_DIMS], count[CMS_H5_MAX_DIMS];

  PetscFunctionBeginUser;
  PetscCheck(h5 && dims, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Cannot write an HDF5 dataset: null handle or dimensions");
  h5_replicated_block(h5, ndims, dims, start, count);
  PetscCall(h5_write_block(h5, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ndims, dims, start, count, data));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5WriteIntReplicated(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt dims[], const PetscInt data[])
{
  PetscInt start[CMS_H5_MAX_DIMS], count[CMS_H5_MAX_DIMS];

  PetscFunctionBeginUser;
  PetscCheck(h5 && dims, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Cannot write an HDF5 dataset: null handle or dimensions");
  h5_replicated_block(h5, ndims, dims, start, count);
  PetscCall(CmsH5WriteInt(h5, name, ndims, dims, start, count, data));
  PetscFunctionReturn(0);
}

/* A fixed-length, null-terminated UTF-8 string type of len characters. */
static void h5_string_type(H5Status *st, size_t len, hid_t *type)
{
  H5CHK(st, "H5Tcopy", *type = H5Tcopy(H5T_C_S1));
  H5CHK(st, "H5Tset_size", H5Tset_size(*type, len + 1));
  H5CHK(st, "H5Tset_strpad", H5Tset_strpad(*type, H5T_STR_NULLTERM));
  H5CHK(st, "H5Tset_cset", H5Tset_cset(*type, H5T_CSET_UTF8));
}

PetscErrorCode CmsH5WriteStrings(CmsH5 h5, const char name[], PetscInt n, const char *const strings[])
{
  H5Status   st   = {0};
  hid_t      type = H5I_INVALID_HID;
  PetscInt64 len  = 0;
  PetscInt   dims[1] = {n}, start[1], count[1];
  char      *buf = NULL;

  PetscFunctionBeginUser;
  PetscCheck(h5 && name && (n <= 0 || strings), PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Cannot write HDF5 strings: null handle, name or strings");
  /* Fixed length (the longest string) rather than variable length: parallel HDF5 cannot write
     variable-length data collectively. */
  for (PetscInt i = 0; i < n; i++) len = PetscMax(len, (PetscInt64)(strings[i] ? strlen(strings[i]) : 0));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &len, 1, MPIU_INT64, MPI_MAX, h5->comm));
  h5_replicated_block(h5, 1, dims, start, count);
  if (count[0] > 0) {
    PetscCall(PetscCalloc1((size_t)count[0] * (size_t)(len + 1), &buf));
    for (PetscInt i = 0; i < n; i++)
      if (strings[i]) memcpy(buf + (size_t)i * (size_t)(len + 1), strings[i], strlen(strings[i]));
  }
  h5_string_type(&st, (size_t)len, &type);
  PetscCall(h5_sync(h5, &st, 0, NULL));
  if (!st.code) PetscCall(h5_write_block(h5, name, type, type, 1, dims, start, count, buf));
  h5_close_id(&type, H5Tclose);
  PetscCall(PetscFree(buf));
  H5RAISE(h5, st, "dataset", name);
  PetscFunctionReturn(0);
}

/* Whether the object at path exists, checking each of its parents first (H5Lexists needs the
   parents to exist). */
static void h5_object_exists(H5Status *st, hid_t file, const char path[], PetscBool *exists)
{
  char   prefix[PETSC_MAX_PATH_LEN];
  size_t len = strlen(path);

  *exists = PETSC_TRUE;
  if (len >= sizeof(prefix)) {
    h5_fail(st, PETSC_ERR_ARG_SIZ, "object name too long");
    return;
  }
  for (size_t i = 1; i <= len && *exists && !st->code; i++) {
    htri_t e = 1;

    if (i < len && path[i] != '/') continue;
    if (path[i - 1] == '/') continue; /* root, or repeated '/' */
    memcpy(prefix, path, i);
    prefix[i] = 0;
    H5CHK(st, "H5Lexists", e = H5Lexists(file, prefix, H5P_DEFAULT));
    *exists = e > 0 ? PETSC_TRUE : PETSC_FALSE;
  }
}

/* Set attribute attr of obj (a group created when missing) to n values of the given types. */
static PetscErrorCode h5_set_attr(CmsH5 h5, const char obj[], const char attr[], hid_t file_type, hid_t mem_type, PetscInt n, const void *v)
{
  H5Status   st = {0};
  PetscBool  exists;
  htri_t     aexists = 0;
  hsize_t    hn      = (hsize_t)n;
  PetscInt64 agree[1] = {n};
  hid_t      lcpl = H5I_INVALID_HID, group = H5I_INVALID_HID, o = H5I_INVALID_HID, space = H5I_INVALID_HID, a = H5I_INVALID_HID;
  char       what[CMS_H5_MSG_LEN];

  PetscFunctionBeginUser;
  PetscCheck(h5 && obj && attr, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Cannot write an HDF5 attribute: null handle, object or name");
  snprintf(what, sizeof(what), "%s of %s", attr, obj);
  if (n < 0 || (n > 0 && !v)) h5_fail(&st, PETSC_ERR_ARG_OUTOFRANGE, "%" PetscInt_FMT " values", n);
  PetscCall(h5_sync(h5, &st, 1, agree));
  H5RAISE(h5, st, "attribute", what);

  h5_object_exists(&st, h5->file, obj, &exists);
  if (!exists) {
    H5CHK(&st, "H5Pcreate", lcpl = H5Pcreate(H5P_LINK_CREATE));
    H5CHK(&st, "H5Pset_create_intermediate_group", H5Pset_create_intermediate_group(lcpl, 1));
    H5CHK(&st, "H5Gcreate2", group = H5Gcreate2(h5->file, obj, lcpl, H5P_DEFAULT, H5P_DEFAULT));
    h5_close_id(&group, H5Gclose);
  }
  H5CHK(&st, "H5Oopen", o = H5Oopen(h5->file, obj, H5P_DEFAULT));
  H5CHK(&st, "H5Aexists", aexists = H5Aexists(o, attr));
  if (aexists > 0) H5CHK(&st, "H5Adelete", H5Adelete(o, attr));
  if (n == 1) H5CHK(&st, "H5Screate", space = H5Screate(H5S_SCALAR));
  else if (n == 0) H5CHK(&st, "H5Screate", space = H5Screate(H5S_NULL));
  else H5CHK(&st, "H5Screate_simple", space = H5Screate_simple(1, &hn, NULL));
  H5CHK(&st, "H5Acreate2", a = H5Acreate2(o, attr, file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (n > 0) H5CHK(&st, "H5Awrite", H5Awrite(a, mem_type, v));
  h5_close_id(&a, H5Aclose);
  h5_close_id(&space, H5Sclose);
  h5_close_id(&o, H5Oclose);
  h5_close_id(&lcpl, H5Pclose);
  PetscCall(h5_sync(h5, &st, 0, NULL));
  H5RAISE(h5, st, "attribute", what);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5SetAttrString(CmsH5 h5, const char obj[], const char attr[], const char value[])
{
  H5Status   st   = {0};
  hid_t      type = H5I_INVALID_HID;
  PetscInt64 len;
  char       what[CMS_H5_MSG_LEN];

  PetscFunctionBeginUser;
  PetscCheck(h5 && obj && attr && value, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Cannot write an HDF5 string attribute: null handle, object, name or value");
  snprintf(what, sizeof(what), "%s of %s", attr, obj);
  len = (PetscInt64)strlen(value);
  h5_string_type(&st, (size_t)len, &type);
  /* Attribute writes are metadata: every rank must pass the same value, so the same length. */
  PetscCall(h5_sync(h5, &st, 1, &len));
  if (!st.code) PetscCall(h5_set_attr(h5, obj, attr, type, type, 1, value));
  h5_close_id(&type, H5Tclose);
  H5RAISE(h5, st, "attribute", what);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5SetAttrReal(CmsH5 h5, const char obj[], const char attr[], PetscInt n, const PetscReal v[])
{
  PetscFunctionBeginUser;
  PetscCall(h5_set_attr(h5, obj, attr, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, v));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5SetAttrInt(CmsH5 h5, const char obj[], const char attr[], PetscInt n, const PetscInt v[])
{
  PetscInt64 *buf = NULL;

  PetscFunctionBeginUser;
  if (v) PetscCall(h5_int64_copy(n, v, &buf));
  PetscCall(h5_set_attr(h5, obj, attr, H5T_STD_I64LE, H5T_NATIVE_INT64, n, buf));
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5Commit(CmsH5 *h5)
{
  CmsH5    h = h5 ? *h5 : NULL;
  H5Status st = {0};
  char     path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN], dir[PETSC_MAX_PATH_LEN];
  int      rank;

  PetscFunctionBeginUser;
  PetscCheck(h, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "CmsH5Commit: no open HDF5 file (already committed or aborted?)");
  *h5  = NULL;
  rank = h->rank;
  memcpy(path, h->path, sizeof(path));
  memcpy(tmp, h->tmp, sizeof(tmp));
  H5CHK(&st, "H5Fflush", H5Fflush(h->file, H5F_SCOPE_GLOBAL));
  H5CHK(&st, "H5Fclose", H5Fclose(h->file));
  if (!st.code) h->file = H5I_INVALID_HID;
  PetscCall(h5_sync(h, &st, 0, NULL));
  /* Data on disk before the name points at it, then the atomic replace, then the directory
     entry on disk (best effort: not every file system syncs directories). */
  if (!st.code && rank == 0) {
    int err = h5_fsync_path(tmp, O_RDONLY);

    if (err) h5_fail(&st, PETSC_ERR_FILE_WRITE, "fsync of %s failed (%s)", tmp, strerror(err));
    else if (rename(tmp, path)) h5_fail(&st, PETSC_ERR_FILE_WRITE, "rename of %s failed (%s)", tmp, strerror(errno));
    else {
      h5_dirname(path, dir, sizeof(dir));
      (void)h5_fsync_path(dir, O_RDONLY | O_DIRECTORY);
    }
  }
  PetscCall(h5_sync(h, &st, 0, NULL));
  if (st.code && rank == 0) (void)unlink(tmp);
  PetscCall(h5_destroy(&h));
  /* Every rank has the same status, so each can raise on its own. */
  PetscCheck(!st.code, PETSC_COMM_SELF, st.code, "Cannot commit HDF5 file %s: %s", path, st.msg);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsH5Abort(CmsH5 *h5)
{
  PetscFunctionBeginUser;
  if (!h5 || !*h5) PetscFunctionReturn(0);
  /* Remove the name first: a rank left waiting in the collective close leaves nothing behind. */
  (void)unlink((*h5)->tmp);
  if ((*h5)->slot >= 0) (void)unlink(registry_lock[(*h5)->slot]);
  PetscCall(h5_destroy(h5));
  PetscFunctionReturn(0);
}

/* Deliberately without PetscFunctionBeginUser/PetscCall: this may run in a signal handler,
   where only async-signal-safe calls (unlink) are allowed. */
PetscErrorCode CmsH5AbortAll(void)
{
  for (int i = 0; i < CMS_H5_MAX_OPEN; i++) {
    if (!registry_used[i]) continue;
    (void)unlink(registry_tmp[i]); /* the slot stays used until its handle is destroyed */
    (void)unlink(registry_lock[i]);
  }
  if (registry_text_used) (void)unlink(registry_text);
  return PETSC_SUCCESS;
}
