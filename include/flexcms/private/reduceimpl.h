#pragma once
/* The body of CmsReduction and the building blocks its methods share, for the reduction layer's
   own files (src/reduce/). A method is a registered type: CmsReductionCreate_<Type> fills
   red->ops and red->data, as KSPCreate_CG does for a KSP. */
#include <petsc/private/petscimpl.h>
#include "cms_reduce.h"

typedef struct _CmsReductionOps *CmsReductionOps;
struct _CmsReductionOps {
  PetscErrorCode (*setfromoptions)(CmsReduction, PetscOptionItems *);
  PetscErrorCode (*setup)(CmsReduction);
  PetscErrorCode (*computebasis)(CmsReduction); /* the raw basis T and its bookkeeping (CmsReductionRecordRaw) */
  PetscErrorCode (*view)(CmsReduction, PetscViewer);
  PetscErrorCode (*destroy)(CmsReduction);
};

struct _p_CmsReduction {
  PETSCHEADER(struct _CmsReductionOps);
  void     *data;       /* the method's */
  PetscBool setupcalled;
  /* inputs */
  Mat       K, M;       /* free-DOF operators (references) */
  IS        is_b;       /* boundary equations (this rank's part), may be empty */
  Vec       sign_w;     /* sign convention weights (optional) */
  Mat       R;          /* geometric rigid-body motions on the free DOFs, n x 6 (optional) */
  PetscInt  nlag;       /* RBE3 multiplier equations of K (interior, zero mass) */
  /* options common to the methods */
  PetscInt  nmodes;        /* requested normal modes */
  PetscInt  block_size;    /* right-hand sides per block in static solves */
  PetscBool orthonormalize;
  PetscReal rigid_tol;     /* rigid if f_i <= rigid_tol * f_max of the reduced model */
  PetscReal dependent_tol; /* drop reduced-mass directions with s_i <= tol * s_max */
  PetscBool dependent_tol_set; /* -cms_dependent_tol given (no automatic retry with a lower one) */
  PetscReal ortho_cond;    /* above this condition number of the scaled Mhat, orthonormalize at the full level */
  PetscInt  max_rigid;     /* more zero modes than this is a mechanism (error) */
  PetscBool check;         /* a posteriori full-model residuals of the final modes */
  PetscReal fmax;          /* -cms_fmax: every normal mode below it (Hz); 0 = off */
  PetscReal resid_tol;     /* normal modes whose eigensolver residual exceeds this fail the run */
  PetscBool allow_unconverged; /* report failed residuals as a warning only */
  PetscReal fmin;              /* -cms_fmin: final modes below it (Hz) are disabled; 0 = off */
  char      enable_list[256];  /* -cms_enable: 1-based final modes enabled explicitly */
  char      disable_list[256]; /* -cms_disable: 1-based final modes disabled explicitly */
  /* the solver objects the methods use, created with the options (prefixes factor_, sturm_ and
     the method's eigensolver prefix) */
  PetscBool   factors;    /* the method factors K or K - sigma M (set by its create) */
  const char *eig_prefix; /* its eigensolver's options prefix ("fixed_", "free_"), or NULL */
  CmsFactor   factor;     /* the shared factorization */
  CmsFactor   sturm;      /* the Sturm count's (-cms_fmax only) */
  EPS         eps;        /* the eigensolver (normal modes requested only) */
  /* raw CMS basis (computebasis) */
  PetscInt        sturm_count;   /* eigenvalues below (2 pi fmax)^2 by the Sturm count, -1 if not used */
  PetscInt        nb;            /* boundary DOF (constraint or attachment modes) */
  PetscInt        nr;            /* raw basis size */
  Mat             T;             /* n x nr dense */
  CmsRawKind     *raw_kind;
  PetscReal      *raw_lambda;    /* eigenvalue of raw normal modes, (rad/s)^2; 0 for constraint modes */
  PetscReal      *raw_resid;     /* eigensolver relative residual of raw normal modes */
  PetscInt        eig_its;
  PetscReal       shift;         /* shift used in the factorization, (rad/s)^2 */
  CmsFactorTimes  factor_times;  /* numeric factorizations performed and their times */
  /* projection */
  PetscReal *Khat, *Mhat; /* nr x nr, column-major, replicated */
  /* final basis */
  PetscInt     nf;
  Mat          Phi;      /* n x nf dense */
  PetscReal   *Q;        /* nr x nf transformation, column-major (raw coords = Q * final coords) */
  PetscReal   *lambda;   /* (rad/s)^2, as computed (rigid modes: round-off, either sign) */
  PetscReal   *frequency; /* Hz: exactly 0 for the modes of kind rigid, sqrt(max(lambda, 0)) / 2 pi else */
  PetscReal   *gen_mass, *gen_stiff;
  CmsModeKind *kind;
  CmsRawKind  *origin;   /* the raw-basis block each final mode draws most of its mass-normalized weight from */
  PetscBool   *enabled;
  PetscReal   *residual; /* full-model relative residual per final mode (-1 if not checked) */
  PetscInt     nrigid, ndependent;
  PetscInt     nrigid_span; /* zero eigenvalues of the final basis's (Khat, Mhat): rigid motions it spans */
  PetscReal    orth_mass;  /* max |Phi^T M Phi - I| */
  PetscReal    orth_stiff; /* max |Phi^T K Phi - Lambda| / max |lambda| */
  PetscBool    orth_full;  /* orth_* measured on the full model (-cms_check), else from Qt Mhat Q, Qt Khat Q */
  PetscInt     nselect_ignored; /* disable requests refused on a raw (not orthonormalized) CMS basis */
};

extern PetscFunctionList CmsReductionList;

/* The building blocks shared by the methods (src/reduce/interface/). */
PetscErrorCode CmsReductionAllocRaw(CmsReduction red, PetscInt nb, PetscInt nr);
/* Raw-basis bookkeeping: nr columns, nb of them boundary modes; the eigenpairs of eig (may be NULL)
   are the columns off .. off + eig->nconv. */
PetscErrorCode CmsReductionRecordRaw(CmsReduction red, PetscInt nb, PetscInt nr, PetscInt off, const CmsEigenResult *eig);
PetscErrorCode CmsReductionProject(CmsReduction red);
PetscErrorCode CmsReductionOrthonormalize(CmsReduction red);
PetscErrorCode CmsReductionRawAsFinal(CmsReduction red);
PetscErrorCode CmsReductionCheck(CmsReduction red);
PetscErrorCode CmsReductionCheckResiduals(CmsReduction red, const char hint[]);
/* /modes/enabled from the defaults (rigid off), -cms_fmin/-cms_fmax, -cms_disable, -cms_enable. */
PetscErrorCode CmsReductionSelectModes(CmsReduction red);
PetscErrorCode CmsReductionCheckModeLists(CmsReduction red);
/* The one factorization of A (red->factor) and its times recorded (stage "factor"). */
PetscErrorCode CmsReductionFactor(CmsReduction red, Mat A, const char what[]);
/* sigma = -shift_rel * mean(diag K / diag M), the automatic shift of the shifted problems. */
PetscErrorCode CmsReductionAutoShift(CmsReduction red, PetscReal shift_rel, PetscReal *sigma);
/* max_j K_jj / M_jj (equations with mass): a lower bound of the largest eigenvalue of (K, M). */
PetscErrorCode CmsReductionDiagonalRatioMax(CmsReduction red, PetscReal *dmax);
/* A = K - sigma M (new) and its factorization. */
PetscErrorCode CmsReductionFactorAt(CmsReduction red, PetscReal sigma, Mat *A);
/* -cms_fmax: the number of normal modes of (A, B) below (2 pi fmax)^2 by the Sturm count, less
   nexclude; *nmodes unchanged when -cms_fmax is not given. */
PetscErrorCode CmsReductionModesBelowFmax(CmsReduction red, Mat A, Mat B, PetscInt nexclude, PetscInt *nmodes);
/* The option that set the number of normal modes, for an error message: -cms_nmodes or -cms_fmax. */
PetscErrorCode CmsReductionModesSource(CmsReduction red, char buf[], size_t len);
PetscErrorCode CmsReductionCheckFmax(CmsReduction red, const CmsEigenResult *eig);
/* The rigid-body modes among the geometric motions red->R (M-orthonormal, checked against K:
   ||K phi|| <= check_tol ||K||_inf ||phi||). */
PetscErrorCode CmsReductionRigidModes(CmsReduction red, PetscReal check_tol, Mat *Phir, PetscInt *nrig);
/* The factorizations and the eigensolver the method needs, created with their options. */
PetscErrorCode CmsReductionCreateSolvers(CmsReduction red);
/* The eigensolver destroyed and the factors released (their times kept): the memory back before
   the projection. */
PetscErrorCode CmsReductionReleaseSolvers(CmsReduction red);
