/* flexcms: the thin executable. Parse options, run the stages, print the summary. */
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "flexcms.h"

static const char help[] = "flexcms: Craig-Bampton, Craig-Chang and modal reduction of finite-element models (solids, shells, beams) for multibody simulation.\n"
                           "Usage: mpirun -n N flexcms -options_file job.yml  (or the options below on the command line)\n"
                           "  -mesh file.msh                    Gmsh MSH 4.1 mesh (ASCII or binary), or a Nastran (.bdf) or Abaqus (.inp) deck: the model\n"
                           "  -matrices K,M  -matrices_dofmap map.csv   or assembled stiffness and mass (PETSc binary, Matrix Market,\n"
                           "                                    CalculiX .sti/.mas); -interface_nodes 12,40-44  -fix_nodes 1-8:xyz\n"
                           "  -material_E, -material_nu, -material_rho   isotropic material of every volume\n"
                           "  -material_<group>_E (_nu, _rho)   override for one physical volume group\n"
                           "  -fix group[:x,y,z,rx,ry,rz],...   fixed supports   -interface group,...  boundary DOF\n"
                           "  -spider group[:rbe3],...          a 6-DOF attachment node tied to each group (RBE2 by default)\n"
                           "  -beams group  -pointmass group    beam elements (-beam_<group>_A ...), point masses (-pointmass_<group>_m ...)\n"
                           "  -shells group,...                 flat shells tri3/quad4 (thickness -shell_<group>_t, material -material_<group>_E ...)\n"
                           "  -cms_method cb|cc|modal  -cms_nmodes N  -output file.h5  -write_matrices DIR\n"
                           "  -cms_fmin F -cms_fmax F -cms_enable 7,8,10-12 -cms_disable 9   mode selection (/modes/enabled)\n"
                           "  -cms_check (full-model residuals, opt-in)  -output_shapes false  -invariants 1,2,7   lean runs\n"
                           "  -output_nodes group,...  -output_xdmf  -output_mbdyn file.fem   node subset, XDMF sidecar, MBDyn modal FEM file\n"
                           "Solver objects: -factor_ (the shared factorization: -factor_type mumps|petsc, flexcms' own MUMPS\n"
                           "  calls or PETSc's MATSOLVERMUMPS; -factor_mat_mumps_icntl_7 ...; -factor_vertex_ordering 0|1: METIS ND\n"
                           "  of the mesh's vertex graph (default on 2+ ranks) or PORD), -sturm_ (the Sturm count's factor),\n"
                           "  -fixed_ (Craig-Bampton's fixed-boundary eigensolver), -free_ (modal, free-interface): SLEPc EPS\n"
                           "  objects, -fixed_eps_type blocklanczos (default) or krylovschur, -fixed_eps_tol 1e-10, -fixed_eps_view.\n"
                           "  -cms_view: the reduction's view (stages, factorizations, eigensolver, modes) after the run.\n"
                           "Exit codes: 0 ok, 1 internal error, 2 bad input, 3 numerical failure, 4 output not written.\n";

static PetscBool cms_traceback = PETSC_FALSE;

PetscErrorCode CmsCheckUnknownOptions(MPI_Comm comm, PetscBool allow); /* src/app/unknown.c */
PetscErrorCode CmsCheckViewerOptions(MPI_Comm comm);                  /* src/app/unknown.c */

/* PETSc's messages for an option value of the wrong type name the value, not the option: find
   the options given that value (on the command line or in an options file) and name them in
   out, e.g. "option -cms_nmodes abc: not an integer". Empty out when mess is not one of them. */
static void OptionValueCulprit(const char *mess, char *out, size_t len)
{
  static const struct {
    const char *pre, *post, *what;
  } pat[] = {
    {"Input string ", " has no integer value", "not an integer"},
    {"Input string ", " has no numeric value", "not a number"},
    {"Unknown logical value: ", NULL, "not a boolean (true or false)"},
  };
  out[0] = 0;
  for (size_t k = 0; k < sizeof(pat) / sizeof(pat[0]) && !out[0]; k++) {
    char        value[256], *all = NULL, *save = NULL, *prev = NULL;
    size_t      lp = strlen(pat[k].pre), lv, used = 0;
    const char *end;
    if (strncmp(mess, pat[k].pre, lp)) continue;
    end = pat[k].post ? strstr(mess + lp, pat[k].post) : mess + strlen(mess);
    if (!end) continue;
    lv = (size_t)(end - (mess + lp));
    if (lv == 0 || lv >= sizeof(value)) continue;
    memcpy(value, mess + lp, lv);
    value[lv] = 0;
    if (PetscOptionsGetAll(NULL, &all) || !all) continue;
    for (char *tok = strtok_r(all, " ", &save); tok; prev = tok, tok = strtok_r(NULL, " ", &save))
      if (prev && prev[0] == '-' && !strcmp(tok, value) && used + strlen(prev) + lv + 4 < len) used += (size_t)snprintf(out + used, len - used, "%s%s %s", used ? ", " : "option ", prev, value);
    if (used) snprintf(out + used, len - used, ": %s", pat[k].what);
    (void)PetscFree(all);
  }
}

/* Concise error messages: the first message of an error, without PETSc's traceback (unless
   -cms_traceback). */
static PetscErrorCode CmsErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  PetscMPIInt rank = 0, size = 1;

  if (cms_traceback) return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
  if (p != PETSC_ERROR_INITIAL) return n;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  {
    char prefix[32] = "";
    if (size > 1) snprintf(prefix, sizeof(prefix), "[%d] ", (int)rank);
    /* one write per message so that ranks do not interleave within a line */
    char culprit[512] = "";
    if (mess && mess[0]) OptionValueCulprit(mess, culprit, sizeof(culprit));
    if (culprit[0]) fprintf(stderr, "%sflexcms: error: %s (%s)\n", prefix, culprit, mess);
    else if (mess && mess[0]) fprintf(stderr, "%sflexcms: error: %s\n", prefix, mess);
    else fprintf(stderr, "%sflexcms: error %d in %s() at %s:%d\n", prefix, (int)n, fun, file, line);
  }
  fflush(stderr);
  return n;
}

static const int cms_ending_signals[] = {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGXCPU};

static void CmsSignalHandler(int sig)
{
  (void)CmsH5AbortAll();
  signal(sig, SIG_DFL);
  raise(sig);
}

/* A log reader that went away (flexcms ... | head) must not end a pipeline stage: the stream
   whose reader is gone is sent to /dev/null and the run goes on (async-signal-safe calls only). */
static void CmsPipeHandler(int sig)
{
  (void)sig;
  for (int fd = 1; fd <= 2; fd++) {
    struct pollfd p = {fd, POLLOUT, 0};
    if (poll(&p, 1, 0) == 1 && (p.revents & (POLLERR | POLLHUP))) {
      int null = open("/dev/null", O_WRONLY);
      if (null >= 0) {
        (void)dup2(null, fd);
        (void)close(null);
      }
    }
  }
}

/* After PETSc's initialization, which installs its own handler (an error and exit 59, no
   clean-up): every catchable signal that ends a process removes the temporary files first and
   then ends the process by the signal's default action; SIGPIPE is survived; SIGXFSZ (the
   file-size limit) is ignored, so that the write fails with EFBIG and the run exits 4. */
static void InstallSignalHandlers(void)
{
  struct sigaction sa;

  memset(&sa, 0, sizeof(sa));
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = CmsSignalHandler;
  for (size_t k = 0; k < sizeof(cms_ending_signals) / sizeof(cms_ending_signals[0]); k++) (void)sigaction(cms_ending_signals[k], &sa, NULL);
  sa.sa_handler = CmsPipeHandler;
  sa.sa_flags   = SA_RESTART;
  (void)sigaction(SIGPIPE, &sa, NULL);
  signal(SIGXFSZ, SIG_IGN);
}

static PetscErrorCode CheckUnusedOptions(MPI_Comm comm, PetscBool strict)
{
  PetscInt n, nleft;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  nleft = n;
  for (PetscInt i = 0; i < n; i++) PetscCall(PetscFPrintf(comm, PETSC_STDERR, "flexcms: %s: option -%s%s%s was not used (misspelled or not applicable)\n", strict ? "error" : "warning", names[i], values[i] ? " " : "", values[i] ? values[i] : ""));
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscCheck(!(strict && nleft), comm, PETSC_ERR_USER_INPUT, "%" PetscInt_FMT " unused option(s) with -cms_strict_options", nleft);
  PetscFunctionReturn(0);
}

/* The stages of a run on created objects; Run() destroys them whatever happens here. */
static PetscErrorCode RunStages(CmsModel model, CmsReduction red, CmsBody body, const CmsOutputOptions *out, const CmsFileList *inputs, PetscLogDouble t_start, PetscBool strict, PetscBool allow_unknown, PetscBool summary)
{
  MPI_Comm       comm = PETSC_COMM_WORLD;
  IS             is_b;
  Vec            w;
  Mat            K, M, R;
  PetscLogDouble t_now;

  PetscFunctionBeginUser;
  PetscCall(CmsOutputCheckPaths(comm, out, inputs));
  PetscCall(CmsOutputCheckModel(comm, out, model));
  PetscCall(CmsBodySetUpModel(body, model));
  PetscCall(CmsModelSetUp(model));
  PetscCall(CmsOutputCheckBasis(comm, out, model, red)); /* a raw basis with rigid motion for an export: from the supports */
  PetscCall(CmsCheckUnknownOptions(comm, allow_unknown)); /* every option is read by now: none may be misspelled */
  PetscCall(CmsModelAssemble(model));
  if (out->matrices) PetscCall(CmsModelWriteMatrices(model, out->matrices_dir));

  PetscCall(CmsModelGetOperators(model, &K, &M));
  PetscCall(CmsModelGetBoundaryIS(model, &is_b));
  PetscCall(CmsModelGetSignWeights(model, &w));
  PetscCall(CmsReductionSetOperators(red, K, M, is_b, w));
  PetscCall(ISDestroy(&is_b));
  PetscCall(VecDestroy(&w));
  {
    CmsModelEquations eqs;
    PetscCall(CmsModelGetEquations(model, &eqs));
    PetscCall(CmsReductionSetMultipliers(red, eqs.nlag_global));
  }
  /* Craig-Chang and modal deflate the rigid modes; every method orients its rigid basis by them */
  PetscCall(CmsModelGetRigidBodyModes(model, &R));
  PetscCall(CmsReductionSetRigidBodyModes(red, R));
  PetscCall(MatDestroy(&R));
  PetscCall(CmsReductionCompute(red));
  PetscCall(CmsOutputCheckBasis(comm, out, model, red)); /* the same, from the rigid motions the raw basis spans */
  if (out->reduced) PetscCall(CmsReductionWriteBinary(red, out->reduced_dir));
  PetscCall(CheckUnusedOptions(comm, strict));

  PetscCall(CmsLogStagePush(CMS_STAGE_WRITE));
  PetscCall(CmsBodyComputeNodes(body, model));
  PetscCall(CmsBodyComputeInvariants(body, model, red));
  PetscCall(CmsBodyComputeParticipation(body, model, red));
  PetscCall(CmsBodyComputeStresses(body, model, red));
  PetscCall(PetscTime(&t_now));
  PetscCall(CmsOutputWrite(out, model, red, body, t_now - t_start));
  PetscCall(CmsLogStagePop());
  PetscCall(PetscTime(&t_now));
  if (summary) PetscCall(CmsSummaryPrint(comm, out, model, red, body, t_now - t_start));
  PetscFunctionReturn(0);
}

/* The "user" method takes its basis from a calling program: the command line cannot give one. */
static PetscErrorCode CheckMethodFromCommandLine(CmsReduction red)
{
  CmsReductionType type;
  PetscBool        user;

  PetscFunctionBeginUser;
  PetscCall(CmsReductionGetType(red, &type));
  PetscCall(PetscStrcmp(type, CMSREDUCTIONUSER, &user));
  PetscCheck(!user, PetscObjectComm((PetscObject)red), PETSC_ERR_USER_INPUT, "-cms_method user: the raw basis of this method is given by a program linked with the library (CmsReductionUserSetBasis()); the flexcms program computes cb, cc or modal");
  PetscFunctionReturn(0);
}

/* The files the run reads: no output may replace one of them. */
static PetscErrorCode InputFiles(int argc, char **argv, CmsFileList *inputs)
{
  char      mesh[PETSC_MAX_PATH_LEN];
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(CmsFileListAddOptionsFiles(inputs, argc, argv));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-mesh", mesh, sizeof(mesh), &set));
  if (set) PetscCall(CmsFileListAdd(inputs, "-mesh", mesh));
  { /* a model from matrices: K, M and the DOF map */
    char    *mats[2] = {NULL, NULL};
    PetscInt n       = 2;
    PetscCall(PetscOptionsGetStringArray(NULL, NULL, "-matrices", mats, &n, &set));
    for (PetscInt i = 0; i < n; i++) {
      if (set && mats[i][0]) PetscCall(CmsFileListAdd(inputs, "-matrices", mats[i]));
      PetscCall(PetscFree(mats[i]));
    }
    PetscCall(PetscOptionsGetString(NULL, NULL, "-matrices_dofmap", mesh, sizeof(mesh), &set));
    if (set) PetscCall(CmsFileListAdd(inputs, "-matrices_dofmap", mesh));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Run(PetscLogDouble t_start, int argc, char **argv)
{
  MPI_Comm         comm  = PETSC_COMM_WORLD;
  CmsModel         model = NULL;
  CmsReduction     red   = NULL;
  CmsBody          body  = NULL;
  CmsOutputOptions out;
  CmsFileList      inputs = {0};
  PetscBool        strict = PETSC_FALSE, allow_unknown = PETSC_FALSE, summary = PETSC_TRUE, help_only = PETSC_FALSE;
  PetscErrorCode   ierr;

  PetscFunctionBeginUser;
  PetscCall(CmsLogStagesRegister());
  PetscCall(PetscOptionsHasHelp(NULL, &help_only));
  PetscCall(CmsProgressSetFromOptions(comm));
  PetscOptionsBegin(comm, NULL, "flexcms", NULL);
  PetscCall(PetscOptionsBool("-cms_strict_options", "Options read late (viewers, PETSc's MUMPS controls) and still unused at the end are an error instead of a warning", NULL, strict, &strict, NULL));
  PetscCall(PetscOptionsBool("-cms_allow_unknown_options", "An unknown (misspelled) option is a warning instead of an error before the run computes anything", NULL, allow_unknown, &allow_unknown, NULL));
  PetscCall(PetscOptionsBool("-cms_summary", "Print the summary table on stdout", NULL, summary, &summary, NULL));
  PetscCall(PetscOptionsBool("-cms_traceback", "Full PETSc error traceback", NULL, cms_traceback, &cms_traceback, NULL));
  PetscOptionsEnd();
  PetscCall(CmsCheckViewerOptions(comm)); /* before the objects read them: PETSc would fail only at the view */

  PetscCall(CmsModelCreate(comm, &model));
  PetscCall(CmsReductionCreate(comm, &red));
  PetscCall(CmsBodyCreate(comm, &body));
  ierr = CmsModelSetFromOptions(model);
  if (!ierr) ierr = CmsReductionSetFromOptions(red);
  if (!ierr) ierr = CheckMethodFromCommandLine(red);
  if (!ierr) ierr = CmsBodySetFromOptions(body);
  if (!ierr) ierr = CmsOutputSetFromOptions(comm, body, &out);
  if (!ierr) ierr = InputFiles(argc, argv, &inputs);
  if (!ierr && !help_only) ierr = RunStages(model, red, body, &out, &inputs, t_start, strict, allow_unknown, summary);
  /* objects are released on success and on failure alike */
  PetscCall(CmsBodyDestroy(&body));
  PetscCall(CmsReductionDestroy(&red));
  PetscCall(CmsModelDestroy(&model));
  PetscCall(CmsFileListDestroy(&inputs));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* Open MPI on one node: the shared-memory transport (pml ob1, btl self,vader) instead of the
   default probe of UCX, which costs a noticeable part of a short run's MPI_Init. Only when every rank runs on this node (mpirun sets
   OMPI_COMM_WORLD_SIZE and _LOCAL_SIZE before exec; a singleton has neither) and the user chose
   no transport (OMPI_MCA_pml, OMPI_MCA_btl, or mpirun --mca, which sets them). Multi-node jobs
   keep Open MPI's own choice; FLEXCMS_MPI_DEFAULTS=0 keeps it always. */
static void MpiTransportDefaults(void)
{
  /* Open MPI's OMPIO opens its shared-file-pointer components with every file; "lockedfile"
     overflows a fixed buffer on paths of about 236 characters and more, and flexcms does not use
     shared file pointers */
  if (!getenv("OMPI_MCA_sharedfp")) setenv("OMPI_MCA_sharedfp", "^lockedfile", 0);
  const char *world = getenv("OMPI_COMM_WORLD_SIZE"), *local = getenv("OMPI_COMM_WORLD_LOCAL_SIZE"), *opt = getenv("FLEXCMS_MPI_DEFAULTS");

  if (opt && !strcmp(opt, "0")) return;
  if (getenv("OMPI_MCA_pml") || getenv("OMPI_MCA_btl")) return;
  if ((world || local) && (!world || !local || strcmp(world, local))) return;
  setenv("OMPI_MCA_pml", "ob1", 0);
  setenv("OMPI_MCA_btl", "self,vader", 0);
}

int main(int argc, char **argv)
{
  PetscErrorCode ierr;
  PetscLogDouble t_start;
  PetscMPIInt    size;
  int            code;

  MpiTransportDefaults();
  /* The ending signals are held from here until flexcms' handler is installed after PETSc's start
     (PETSc's own handler would end the run with exit 59, without clean-up), and then delivered to
     it. They are held before MPI starts: the threads MPI_Init creates inherit the mask, so none of
     them takes a signal that the main thread holds (a thread that did not hold it would run
     PETSc's handler, or end the run, while PETSc starts). */
  sigset_t ending, old;
  sigemptyset(&ending);
  for (size_t k = 0; k < sizeof(cms_ending_signals) / sizeof(cms_ending_signals[0]); k++) sigaddset(&ending, cms_ending_signals[k]);
  sigprocmask(SIG_BLOCK, &ending, &old);
  /* MPI first, so that the options files are checked before PETSc reads them (inside its
     initialization, where an error is a traceback) and a bad one ends every rank cleanly; PETSc
     reads them on rank 0 only and broadcasts them, so rank 0 checks and tells the others */
  if (MPI_Init(&argc, &argv) != MPI_SUCCESS) return CMS_EXIT_INTERNAL;
  {
    int rank;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    code = rank ? 0 : CmsCheckOptionsFiles(argc, argv, rank);
    MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD); /* after rank 0's message */
    if (code) {
      MPI_Finalize();
      sigprocmask(SIG_SETMASK, &old, NULL); /* a signal held meanwhile ends the process now */
      return code;
    }
  }
  ierr = SlepcInitialize(&argc, &argv, NULL, help);
  if (!ierr) InstallSignalHandlers();
  sigprocmask(SIG_SETMASK, &old, NULL);
  if (ierr) {
    MPI_Finalize();
    return CMS_EXIT_INTERNAL;
  }
  (void)PetscTime(&t_start);
  (void)PetscOptionsGetBool(NULL, NULL, "-cms_traceback", &cms_traceback, NULL);
  (void)PetscPushErrorHandler(CmsErrorHandler, NULL);
  ierr = Run(t_start, argc, argv);
  if (ierr) (void)CmsLogStagesUnwind();
  if (ierr) {
    code = CmsExitCodeFromError(ierr);
    (void)CmsH5AbortAll();
    (void)MPI_Comm_size(PETSC_COMM_WORLD, &size);
    fprintf(stderr, "flexcms: failed (exit code %d: %s)\n", code, code == CMS_EXIT_INPUT ? "bad input" : code == CMS_EXIT_NUMERICAL ? "numerical failure" : code == CMS_EXIT_IO ? "output not written" : "internal error");
    fflush(stderr);
    if (size > 1) MPI_Abort(PETSC_COMM_WORLD, code);
    if (CmsH5Abandoned()) _exit(code); /* an abandoned HDF5 file: HDF5's clean-up in MPI_Finalize would crash */
    (void)PetscPopErrorHandler();
    (void)SlepcFinalize();
    MPI_Finalize();
    return code;
  }
  (void)PetscPopErrorHandler();
  ierr = SlepcFinalize();
  MPI_Finalize(); /* PETSc leaves it to whoever initialized MPI */
  return ierr ? CMS_EXIT_INTERNAL : CMS_EXIT_OK;
}
