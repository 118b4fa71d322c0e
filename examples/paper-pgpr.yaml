# The paper's section 6.1 set-up (Cherubini et al. 2009) with PG with Parameter Relevance:
# k = 8 learned parameters (Z_st, Y_ds, Y_ss, Z_sw, X_tot, X_sw0, X_ds, K_R); ss%, K_S and Y_ft
# fixed at hand-tuned values; Lambda = 2 so p = Lambda k = 16 policies per iteration; N_iter = 20;
# a circular task. Bounds and initial values are sim_worker.simulation.gait.GAIT_PARAMETERS' defaults;
# eps is 5% of each parameter's box. Both examples hold the same learning settings; only the
# algorithm differs. The relevance test and PR_start (the paper prints neither) are the lab's
# defaults, fixed before any reproduction ran (docs/engine.md): PR_start = ceil(2 / (1 - lambda))
# = 10 (two memory lengths of the forgetting factor); rule null-quantile: R^i(j) is kept when above
# the median of its permutation null, built from the iteration's own policies (the same at any
# fitness scale). T_r is the `fixed` rule's threshold (the paper's form), unused here: the largest
# relevance a null parameter showed over 3 PG sessions of model 2 (docs/learning.md). The guards
# beyond Fig. 5 are off. Each X^i is re-walked on 4 held-out seeds (the spec default).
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
relevance: null-quantile  # line 15's test (docs/engine.md)
null_quantile: 0.5 # kept while R^i(j) is above the median of its null
null_draws: 200
T_r: 0.135         # the `fixed` rule's threshold, in fitness units: see docs/learning.md
PR_start: 10       # every parameter is kept while i < PR_start
one_freeze_per_iteration: false  # guards beyond Fig. 5: off
min_policies: 0
lambda: 0.8        # forgetting factor of the relevance
split: false
task: {kind: circle, duration_s: 20.0, radius_m: 1.0, speed_m_per_s: 0.15}
weights: {lambda_L: 0.1, lambda_P: 1.0}
seed: 2009
robot_kind: simulated
