foreach(name task_record failure_class squeue_parse sacct_parse jobcomp_parse slurm_commands process_runner
             atomic_file case_file_names manifest run_result_json result_file)
  sievebench_add_test(slurm_${name}_test LABELS unit SOURCES ${name}_test.cpp LIBS sievebench::slurm)
endforeach()
sievebench_add_test(slurm_backend_test LABELS unit SOURCES slurm_backend_test.cpp LIBS sievebench::slurm)
sievebench_add_test(slurm_run_task_test LABELS unit SOURCES run_task_test.cpp LIBS sievebench::slurm)

# Real loopback cluster (scripts/slurm-local-cluster.sh); skips when Slurm is not installed.
sievebench_add_test(slurm_local_cluster_test LABELS slurm SOURCES local_cluster_test.cpp
                    LIBS sievebench::slurm)
