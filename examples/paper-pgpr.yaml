# The paper's section 6.1 set-up (Cherubini et al. 2009) with PG with Parameter Relevance:
# k = 8 learned parameters (Z_st, Y_ds, Y_ss, Z_sw, X_tot, X_sw0, X_ds, K_R); ss%, K_S and Y_ft
# fixed at hand-tuned values; Lambda = 2 so p = Lambda k = 16 policies per iteration; N_iter = 20;
# a circular task. Bounds and initial values are sim_worker.gait.GAIT_PARAMETERS' defaults;
# eps is 5% of each parameter's box. Both examples hold the same learning settings; only the
# algorithm differs. T_r and PR_start (the paper prints neither) are calibrated on this simulator's
# own relevance values: R^i(j) is mostly 0.01-0.4 here (median 0.12), and T_r = 0.05 with
# PR_start = 5 froze 3 parameters at iteration 5 and all 8 by iteration 20. T_r = 0.0125 with
# PR_start = 10 freezes 3-6 parameters between iterations 10 and 17 and saves 11-22 % of the
# experiments at PG's best fitness (3 seeds; docs/learning.md, bench/paper_campaigns.py).
name: "PGPR, paper section 6.1"
algorithm: pgpr
parameters:
  - {name: Z_st}
  - {name: Y_ds}
  - {name: Y_ss}
  - {name: Z_sw}
  - {name: X_tot}
  - {name: X_sw0}
  - {name: X_ds}
  - {name: K_R}
  - {name: ss_ratio, learned: false}
  - {name: K_S, learned: false}
  - {name: Y_ft, learned: false}
eta: 0.05          # step: 5% of each parameter's box per iteration (eta_mode fraction)
eta_mode: fraction
Lambda: 2
N_iter: 20
T_r: 0.0125        # relevance threshold (PGPR only), in fitness units: see docs/learning.md
PR_start: 10       # every parameter is kept while i < PR_start
lambda: 0.8        # forgetting factor of the relevance
split: false
task: {kind: circle, duration_s: 20.0, radius_m: 1.0, speed_m_per_s: 0.15}
weights: {lambda_L: 0.1, lambda_P: 1.0}
seed: 2009
robot_kind: simulated
