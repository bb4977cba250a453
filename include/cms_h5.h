#pragma once
/* A small parallel HDF5 writing layer (MPI-IO, collective transfers) for the results file.

   The file is written under a temporary name "<path>.tmp.<pid of rank 0>" in the directory of
   the final path and only CmsH5Commit() renames it onto <path> (POSIX rename: an atomic
   replace), so an interrupted or failed run never leaves a partial file at <path> and never
   touches the previous one.

   Object names are absolute HDF5 paths ("/modes/shapes"); missing intermediate groups are
   created. Arrays are row-major (C order). PetscReal is stored as IEEE float64, PetscInt as
   int64 whatever sizeof(PetscInt), strings as fixed-length, null-terminated UTF-8 (h5py reads
   them as bytes: use .decode() or Dataset.asstr()).

   Every function below taking a CmsH5 is collective on the communicator given to
   CmsH5Create(), and its errors are collective too: when HDF5 or an argument check fails on
   any rank, every rank returns the same error (PETSC_ERR_FILE_WRITE, or PETSC_ERR_ARG_* for
   bad arguments) with a message naming the file and the object. The handle then stays
   usable for CmsH5Abort(). */
#include <petscsys.h>

typedef struct _n_CmsH5 *CmsH5;

/* Create "<path>.tmp.<pid of rank 0>" for writing with MPI-IO. Fails with PETSC_ERR_FILE_OPEN,
   naming the path, when the directory of <path> does not exist or is not writable. */
PetscErrorCode CmsH5Create(MPI_Comm comm, const char path[], CmsH5 *h5);

/* Write a distributed dataset of global shape gdims[ndims] (1 <= ndims <= 3): each rank gives
   the block start[]..start[]+count[] of it, row-major in local[]. A rank with an empty block
   (some count[d] == 0) still calls, and local may then be NULL. The blocks must tile the
   dataset: the sum of the block sizes must equal the dataset size. */
PetscErrorCode CmsH5WriteReal(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const PetscReal local[]);
/* The same stored as IEEE float32 (the values rounded to single precision). */
PetscErrorCode CmsH5WriteRealSingle(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const PetscReal local[]);
PetscErrorCode CmsH5WriteInt(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt gdims[], const PetscInt start[], const PetscInt count[], const PetscInt local[]);

/* Write a small array of shape dims[ndims] given identically on every rank (rank 0's copy is
   written). */
PetscErrorCode CmsH5WriteRealReplicated(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt dims[], const PetscReal data[]);
PetscErrorCode CmsH5WriteIntReplicated(CmsH5 h5, const char name[], PetscInt ndims, const PetscInt dims[], const PetscInt data[]);

/* Write a 1-D dataset of n strings given identically on every rank (rank 0's copy), stored
   with the length of the longest one; NULL entries are written as empty strings. */
PetscErrorCode CmsH5WriteStrings(CmsH5 h5, const char name[], PetscInt n, const char *const strings[]);

/* Set (or replace) an attribute of the group or dataset obj; obj is created as a group, with
   its parents, when it does not exist. Values must be identical on every rank. A numeric
   attribute with n == 1 is a scalar, otherwise a 1-D array of n values. */
PetscErrorCode CmsH5SetAttrString(CmsH5 h5, const char obj[], const char attr[], const char value[]);
PetscErrorCode CmsH5SetAttrReal(CmsH5 h5, const char obj[], const char attr[], PetscInt n, const PetscReal v[]);
PetscErrorCode CmsH5SetAttrInt(CmsH5 h5, const char obj[], const char attr[], PetscInt n, const PetscInt v[]);

/* Flush and close the file, then rank 0 syncs it to disk and renames it onto the final path.
   The handle is destroyed and *h5 set to NULL, also on failure (the temporary file is then
   removed and the previous file at the final path is untouched). */
PetscErrorCode CmsH5Commit(CmsH5 *h5);

/* Discard the file being written: remove the temporary file (each calling rank tries; it is
   done before closing), close the file ignoring HDF5 errors, destroy the handle, set *h5 to
   NULL. The previous file at the final path is untouched. A no-op when *h5 is NULL, so error
   paths may call it after CmsH5Commit(). Closing an MPI-IO file is collective in HDF5, so call
   it on every rank of the communicator; a rank that fails alone should instead call
   CmsH5AbortAll() and exit (MPI_Abort). */
PetscErrorCode CmsH5Abort(CmsH5 *h5);

/* Remove the temporary files of every handle not yet committed or aborted, on the calling
   rank alone. Only calls unlink(2), so it is async-signal-safe: meant for a signal handler or
   for main's error path just before exiting. The handles stay allocated (the process is
   expected to exit); a later CmsH5Abort() on them is still correct. */
PetscErrorCode CmsH5AbortAll(void);
/* Whether a file was abandoned after a failed write (see h5io.c): HDF5's own clean-up in
   MPI_Finalize would then crash, so the process must end without it. */
PetscBool CmsH5Abandoned(void);

/* The temporary file of an atomic write of path by this process: "<path>.tmp.<host>.<pid>"
   (src/output/tempfiles.c). */
void CmsTempName(const char path[], char tmp[], size_t len);
