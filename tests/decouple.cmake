# Craig-Bampton's interior problem on K in place (CmsMatDecouple/Recouple) and the direct MUMPS
# interface on it (random SPD matrix, boundary rows on every rank).
cms_c_test(NAME test_decouple SOURCES test_decouple.c NP 1 2 3)
