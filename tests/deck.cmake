# Deck readers (src/mesh/deck.c, nastran.c, abaqus.c): Nastran bulk data and Abaqus/CalculiX
# input into the neutral deck structure (include/cms_deck.h).
# test_deck_digest reads decks and prints what it read (JSON) for the Python checks.
add_executable(test_deck_digest test_deck_digest.c)
target_link_libraries(test_deck_digest PRIVATE flexcms_core)
target_compile_options(test_deck_digest PRIVATE -Wall -Wextra)
# The same digest with AddressSanitizer and UndefinedBehaviorSanitizer built into the readers,
# for the fuzz test (the library build need not be a sanitizer build).
set(CMS_DECK_READER_SOURCES
    ${PROJECT_SOURCE_DIR}/src/mesh/deck.c ${PROJECT_SOURCE_DIR}/src/mesh/nastran.c
    ${PROJECT_SOURCE_DIR}/src/mesh/abaqus.c ${PROJECT_SOURCE_DIR}/src/mesh/gmsh.c
    ${PROJECT_SOURCE_DIR}/src/mesh/deckmesh.c ${PROJECT_SOURCE_DIR}/src/util/misc.c
    ${PROJECT_SOURCE_DIR}/src/elements/solid.c ${PROJECT_SOURCE_DIR}/src/elements/quadrature.c)
add_executable(test_deck_digest_asan test_deck_digest.c ${CMS_DECK_READER_SOURCES})
target_include_directories(test_deck_digest_asan PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src/elements)
target_link_libraries(test_deck_digest_asan PRIVATE PkgConfig::PETSC MPI::MPI_C ${MATH_LIBRARY})
target_compile_options(test_deck_digest_asan PRIVATE -Wall -Wextra -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(test_deck_digest_asan PRIVATE -fsanitize=address,undefined)

set(CMS_DECK_ENV "${CMS_TEST_ENV};DECK_DIGEST=$<TARGET_FILE:test_deck_digest>;DECK_DIGEST_ASAN=$<TARGET_FILE:test_deck_digest_asan>;DECK_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data/decks;PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}")
function(cms_deck_test name script)
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${CMS_DECK_ENV}" TIMEOUT 300)
endfunction()
# Nastran: hand-computed values (tests/data/decks/nastran) and pyNastran 1.4.1 as an independent
# reader, also of decks it writes from bundled Gmsh meshes (compared with CmsMeshLoadGmsh).
cms_deck_test(deck_nastran test_deck_nastran.py)
# Abaqus/CalculiX: hand-computed values (tests/data/decks/abaqus) and INP files written by meshio
# from bundled Gmsh meshes (compared with CmsMeshLoadGmsh).
cms_deck_test(deck_abaqus test_deck_abaqus.py)
# Quadratic node orders through exact volumes of curved elements (CmsElemSolidMatrices).
cms_deck_test(deck_elements test_deck_elements.py)
# Bad decks: every malformed or unsupported card and keyword is an input error naming file,
# line and card; error paths release what they allocated (sanitizer digest, -malloc_dump).
cms_deck_test(deck_bad test_deck_bad.py)
# Mutated decks (fixed seed) through the sanitizer digest: success or a clean input error, never
# a crash, a sanitizer report, a leak or a hang.
cms_deck_test(deck_fuzz test_deck_fuzz.py)
# Decks as the model (src/mesh/deckmesh.c, src/model/deckopts.c): the same part from Gmsh, from
# a pyNastran BDF and a meshio INP gives the same K, M and frequencies; RBE2/RBE3/CONM2/ASET1
# and CBAR/PBAR cards give the model of the equivalent options; command-line overrides.
foreach(np 1 2)
  cms_py_test(NAME deck_run_np${np} SCRIPT test_deck_run.py ARGS --np ${np})
  set_tests_properties(deck_run_np${np} PROPERTIES PROCESSORS ${np})
endforeach()
# Against CalculiX ccx (*FREQUENCY on the same INP: hex8 to ccx's digits, tet10 and tet4 within
# the mass quadrature difference, which is reproduced exactly; an S4 plate, which ccx expands into
# C3D8I bricks, within 4% of ccx and 1.5% of Leissa) and the example decks meshes/bar_deck.*.
foreach(np 1 2)
  cms_py_test(NAME deck_ccx_np${np} SCRIPT test_deck_ccx.py ARGS --np ${np})
  set_tests_properties(deck_ccx_np${np} PROPERTIES PROCESSORS ${np} SKIP_RETURN_CODE 77)
endforeach()
# Decks the model cannot take as they stand: exit 2 naming file, line and card, no output.
foreach(np 1 2)
  cms_py_test(NAME deck_model_bad_np${np} SCRIPT test_deck_model_bad.py ARGS --np ${np})
  set_tests_properties(deck_model_bad_np${np} PROPERTIES PROCESSORS ${np})
endforeach()
# Shells from decks: CQUAD4/CTRIA3 with PSHELL (pyNastran BDF) and S4/S3/S4R with *SHELL SECTION
# give the K, M and frequencies of the same plate from Gmsh with -shells.
foreach(np 1 2)
  cms_py_test(NAME deck_shells_np${np} SCRIPT test_deck_shells.py ARGS --np ${np})
  set_tests_properties(deck_shells_np${np} PROPERTIES PROCESSORS ${np})
endforeach()
# Nastran RBE3 with unequal weights (reference motion = the weighted rigid fit, recomputed with
# numpy) and CONM2 with an offset mass centre (CID 0, -1, CORD2R: the frequencies of the mass on a
# moved RBE2 node; rigid-body mass properties in closed form).
foreach(np 1 2)
  cms_py_test(NAME deck_rbe3_conm2_np${np} SCRIPT test_deck_rbe3_conm2.py ARGS --np ${np})
  set_tests_properties(deck_rbe3_conm2_np${np} PROPERTIES PROCESSORS ${np})
endforeach()
# The readers' decimal conversion without strtod (DeckFastReal) equals strtod bit for bit on
# random decimals, midpoint cases and 17-digit doubles; non-decimals are left to strtod.
cms_c_test(NAME test_deck_decimal SOURCES test_deck_decimal.c NP 1)
