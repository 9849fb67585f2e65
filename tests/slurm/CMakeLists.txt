# slurm/submit.sh on a real single-node cluster against a local run (needs root, slurm-wlm
# and munge, which scripts/install-deps.sh installs; skipped otherwise).
add_test(NAME slurm.array_matches_local
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/array_matches_local.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:efference>)
set_tests_properties(slurm.array_matches_local PROPERTIES LABELS "unit;slurm" SKIP_RETURN_CODE 77
                     TIMEOUT 300)
# slurm/submit.sh's pre-emption path: a train task requeued with scontrol requeue stops on
# SIGTERM, resumes, and the results are the bytes of a local run.
add_test(NAME slurm.requeue_matches_local
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/requeue_matches_local.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:efference>)
set_tests_properties(slurm.requeue_matches_local PROPERTIES LABELS "unit;slurm"
                     SKIP_RETURN_CODE 77 TIMEOUT 300)
# slurm/submit-paper.sh: all seven experiments and the comparison in one call, against a
# stand-in sbatch (no cluster).
add_test(NAME slurm.paper_submits_all
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paper_submits_all.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:efference>)
set_tests_properties(slurm.paper_submits_all PROPERTIES LABELS "unit;slurm" TIMEOUT 60)
# A [sweep] job: one train array over its trained variants x runs, the detection-only
# variants recounted by the analyse step; the bytes of a local run of the sweep.
add_test(NAME slurm.sweep_matches_local
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_matches_local.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:efference>)
set_tests_properties(slurm.sweep_matches_local PROPERTIES LABELS "unit;slurm" SKIP_RETURN_CODE 77
                     TIMEOUT 300)
