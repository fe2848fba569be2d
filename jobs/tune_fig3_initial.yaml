# Ipopt's starting point for jobs/tune_fig3.yaml (`initial:`): the gains an earlier, longer run of
# that job found (2026-12-17, commit d854661's job: four training draws, 20 s runs, three
# cutting-plane rounds, 1249 s of tuning, not converged; docs/tuning.md, "Results of the shipped
# job", the run before this one). The job reads only the gains it varies from this file; its
# comparisons stay against the paper's gains (the scenario's). Same schema as gains.yaml.
{k1: 4.015445818640707, alpha1: 30.27912070386243, k2: 12.295310268212877, alpha2: 4.452578818092538, K_r: [10, 10, 10, 757.4691260110875, 442.2346206692495, 825.0276111798499, 925.0049302277921, 1385.4179921499724], alpha_r: [5, 5, 5, 11059.23890945109, 97051.37442424169, 85862.70579271515, 99951.96229371753, 99834.78004306705]}
