foreach(name task_record failure_class squeue_parse sacct_parse jobcomp_parse slurm_commands process_runner
             case_file_names manifest run_result_json result_file)
  sievebench_add_test(slurm_${name}_test LABELS unit SOURCES ${name}_test.cpp LIBS sievebench::slurm)
endforeach()
sievebench_add_test(slurm_backend_test LABELS unit SOURCES slurm_backend_test.cpp LIBS sievebench::slurm)
sievebench_add_test(slurm_run_task_test LABELS unit SOURCES run_task_test.cpp LIBS sievebench::slurm)

# Real loopback cluster (scripts/slurm-local-cluster.sh); skips when Slurm is not installed.
sievebench_add_test(slurm_local_cluster_test LABELS slurm SOURCES local_cluster_test.cpp
                    LIBS sievebench::slurm)
# `sievebench work --backend slurm` end to end on the loopback cluster, against a local run.
sievebench_add_test(slurm_sweep_test LABELS slurm SOURCES slurm_sweep_test.cpp LIBS sievebench::slurm)
target_compile_definitions(slurm_sweep_test PRIVATE SIEVEBENCH_EXE="$<TARGET_FILE:sievebench>")
add_dependencies(slurm_sweep_test sievebench)
