// The shipped Fig. 3 job as it was before its joints' gains became two scales (2026-12-17):
// each joint's K_r in [100, 3000] and alpha_r in [10, 1e5] a variable of its own, Ipopt's start
// jobs/tune_fig3_initial.yaml, 20 random probes of the inner loop. The inner loop's tests that
// measured its probes and cases keep that problem (the rest of the job is the shipped file's).
#pragma once

#include "sim/scenario.hpp"
#include "sim/tune/job.hpp"

inline ars::tune::Job per_joint_fig3_job() {
  using ars::tune::GainVariable;
  ars::tune::Job job = ars::tune::load_job(ARS_SOURCE_DIR "/jobs/tune_fig3.yaml");
  std::vector<GainVariable> vars;
  for (const GainVariable& v : job.variables)
    if (v.kind != GainVariable::Kind::K_r && v.kind != GainVariable::Kind::alpha_r)
      vars.push_back(v);
  for (GainVariable::Kind kind : {GainVariable::Kind::K_r, GainVariable::Kind::alpha_r})
    for (int i = 3; i <= 7; ++i) {
      GainVariable v;
      v.kind = kind;
      v.index = i;
      v.lower = kind == GainVariable::Kind::K_r ? 100 : 10;
      v.upper = kind == GainVariable::Kind::K_r ? 3000 : 1e5;
      vars.push_back(v);
    }
  job.variables = vars;
  job.inner_probes = 20;
  const ars::runtime::Gains loaded =
      ars::sim::load_gains(ARS_SOURCE_DIR "/jobs/tune_fig3_initial.yaml");
  ars::tune::GainSet g = job.start;
  for (const GainVariable& v : job.variables) v.set(g, v.get(loaded));
  job.initial = g;
  return job;
}
