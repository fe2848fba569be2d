# Ipopt's starting point for jobs/tune_fig3.yaml (`initial:`), from two earlier runs of that job
# (neither converged; docs/tuning.md, "Results of the shipped job"): the outer gains k1, alpha1,
# k2, alpha2 of the 10-iteration run timed on 2026-12-17 (32 draws of 16 s; its joint gains broke
# the inner loop's condition, rho 1.353, and three validation seeds diverged), the joints' K_r and
# alpha_r of the earlier 1249 s run (commit d854661's job, jobs/tune_fig3_initial.yaml; the search
# at them finds rho 0.9998). Over the job's 32 training draws this point meets every
# specification of the job (the v_z recovery, the rotor and joint margins), which neither run's
# own result does (the earlier one saturates the rotors and misses the recovery band). The job
# reads only the gains it varies; its comparisons stay against the paper's gains.
{k1: 4.281056458247223, alpha1: 30.025232446656798, k2: 17.485719135656325, alpha2: 4.166666039590392, K_r: [10, 10, 10, 757.4691260110875, 442.2346206692495, 825.0276111798499, 925.0049302277921, 1385.4179921499724], alpha_r: [5, 5, 5, 11059.23890945109, 97051.37442424169, 85862.70579271515, 99951.96229371753, 99834.78004306705]}
