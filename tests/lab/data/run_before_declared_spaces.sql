BEGIN TRANSACTION;
CREATE TABLE episodes (
    run TEXT NOT NULL REFERENCES runs(name),
    episode INTEGER NOT NULL,
    status TEXT NOT NULL,
    n_trials INTEGER NOT NULL,
    best_x TEXT,
    best_mean REAL,
    best_samples INTEGER,
    optimizer_state TEXT,
    updated_utc TEXT NOT NULL,
    PRIMARY KEY (run, episode)
);
INSERT INTO "episodes" VALUES('before',0,'running',0,NULL,NULL,NULL,NULL,'2026-12-15T21:07:14Z');
CREATE TABLE individuals (
    run TEXT NOT NULL REFERENCES runs(name),
    individual INTEGER NOT NULL,
    episode INTEGER NOT NULL,
    rank INTEGER NOT NULL,
    x TEXT NOT NULL,
    params TEXT,
    episode_mean REAL NOT NULL,
    episode_samples INTEGER NOT NULL,
    PRIMARY KEY (run, individual)
);
CREATE TABLE lab_discards (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    attempt INTEGER NOT NULL,
    why TEXT NOT NULL,
    discarded_utc TEXT NOT NULL,
    PRIMARY KEY (run, trial_index, attempt)
);
INSERT INTO "lab_discards" VALUES('before',1,1,'cable caught','2026-12-15T21:07:17Z');
CREATE TABLE lab_issued (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    x TEXT NOT NULL,
    params TEXT NOT NULL,
    seed INTEGER NOT NULL,
    issued_unix_s REAL NOT NULL,
    issued_utc TEXT NOT NULL,
    PRIMARY KEY (run, trial_index)
);
INSERT INTO "lab_issued" VALUES('before',0,'[0.3333333333333335, 0.4, 0.4999999999999999, 0.6, 0.5454545454545454, 0.39999999999999997, 0.37499999999999994, 0.3, 0.4090543182332027]','{"psi": 1.6, "a_swing": 0.1, "a_shift": 0.06, "lambda_footswing": 0.3, "lambda_footpitch": 0.03, "a_footpitch": 0.02, "rho_footpitch": 0.0, "lambda_legspread": 0.04, "a_arms": 0.2, "k_r": 0.15, "k_p": 0.03, "phi_reset": -0.19999999999999984, "t_trans": 0.15}',3248529207288434072,1.79736883507474422454e+09,'2026-12-15T21:07:15Z');
INSERT INTO "lab_issued" VALUES('before',1,'[0.3333333333333335, 0.4, 0.4999999999999999, 0.6, 0.5454545454545454, 0.39999999999999997, 0.37499999999999994, 0.3, 0.4090543182332027]','{"psi": 1.6, "a_swing": 0.1, "a_shift": 0.06, "lambda_footswing": 0.3, "lambda_footpitch": 0.03, "a_footpitch": 0.02, "rho_footpitch": 0.0, "lambda_legspread": 0.04, "a_arms": 0.2, "k_r": 0.15, "k_p": 0.03, "phi_reset": -0.19999999999999984, "t_trans": 0.15}',6665534051892137817,1.79736883672648191457e+09,'2026-12-15T21:07:16Z');
INSERT INTO "lab_issued" VALUES('before',2,'[0.3333333333333335, 0.4, 0.4999999999999999, 0.6, 0.5454545454545454, 0.39999999999999997, 0.37499999999999994, 0.3, 0.4090543182332027]','{"psi": 1.6, "a_swing": 0.1, "a_shift": 0.06, "lambda_footswing": 0.3, "lambda_footpitch": 0.03, "a_footpitch": 0.02, "rho_footpitch": 0.0, "lambda_legspread": 0.04, "a_arms": 0.2, "k_r": 0.15, "k_p": 0.03, "phi_reset": -0.19999999999999984, "t_trans": 0.15}',6606139770143732986,1.79736884081092905996e+09,'2026-12-15T21:07:20Z');
CREATE TABLE lab_tracks (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    heading_deg REAL NOT NULL,
    time_s TEXT NOT NULL,
    x_m TEXT NOT NULL,
    y_m TEXT NOT NULL,
    PRIMARY KEY (run, trial_index)
);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT INTO "meta" VALUES('schema_version','1');
CREATE TABLE runs (
    name TEXT PRIMARY KEY,
    configuration TEXT NOT NULL,
    source TEXT NOT NULL,
    identity TEXT NOT NULL,
    identity_hash TEXT NOT NULL,
    episodes_planned INTEGER NOT NULL,
    created_utc TEXT NOT NULL
);
INSERT INTO "runs" VALUES('before','real-robot','gaitopt robot','{"base": [], "budget_trials": 5, "lab": {"heading_deg": 15.0}, "name": "real-robot", "optimizer": {"method": "pgrl", "preset": "pgrl2", "settings": []}, "parameter_set": ["psi", "a_swing", "a_shift", "lambda_footswing", "lambda_footpitch", "a_footpitch", "k_r", "k_p", "phi_reset"], "parameter_set_label": "real", "problem": null, "protocol": {"reevals": 10, "top_k": 10}, "resolved_optimizer_settings": {"B": 10, "M": 3, "eps": 0.015, "eta_max": 0.7, "eta_min": 0.3, "eta_unit": "eps-diagonal", "g": 100, "nu": 0.015, "policy_samples": 3, "samples_per_vector": 3, "sequential_sampling": true}, "seed": 0, "start": "hand-tuned", "trial": {"d_exp_m": 0.5, "disturbances": true, "extra": [], "gyro_feedback": true, "phase_reset": true}}','d10eb4067b0bd623abb531bf1a69179f3790096f41cb28b54b9d1ad1237b8b7d',1,'2026-12-15T21:07:14Z');
CREATE TABLE trials (
    run TEXT NOT NULL REFERENCES runs(name),
    phase TEXT NOT NULL,
    episode INTEGER NOT NULL,
    trial_index INTEGER,
    individual INTEGER,
    repetition INTEGER,
    x TEXT NOT NULL,
    params TEXT,
    seed INTEGER NOT NULL,
    fitness REAL NOT NULL,
    distance_m REAL,
    time_s REAL,
    fell INTEGER,
    reached INTEGER,
    reason TEXT,
    speed_mps REAL,
    top_speed_mps REAL,
    outcome TEXT NOT NULL,
    duration_s REAL NOT NULL,
    worker TEXT NOT NULL,
    finished_utc TEXT NOT NULL
);
INSERT INTO "trials" VALUES('before','search',0,0,NULL,NULL,'[0.3333333333333335, 0.4, 0.4999999999999999, 0.6, 0.5454545454545454, 0.39999999999999997, 0.37499999999999994, 0.3, 0.4090543182332027]','{"psi": 1.6, "a_swing": 0.1, "a_shift": 0.06, "lambda_footswing": 0.3, "lambda_footpitch": 0.03, "a_footpitch": 0.02, "rho_footpitch": 0.0, "lambda_legspread": 0.04, "a_arms": 0.2, "k_r": 0.15, "k_p": 0.03, "phi_reset": -0.19999999999999984, "t_trans": 0.15}',3248529207288434072,1.2,0.5,5.0,0,1,'reached',0.1,NULL,'{"attempt": 1, "distance_m": 0.5, "fell": false, "fitness": 1.2, "reached": true, "reason": "reached", "source": "measurement", "speed_mps": 0.1, "time_s": 5.0, "top_speed_mps": null}',7.79110193252563476562e-01,'operator','2026-12-15T21:07:15Z');
INSERT INTO "trials" VALUES('before','search',0,1,NULL,NULL,'[0.3333333333333335, 0.4, 0.4999999999999999, 0.6, 0.5454545454545454, 0.39999999999999997, 0.37499999999999994, 0.3, 0.4090543182332027]','{"psi": 1.6, "a_swing": 0.1, "a_shift": 0.06, "lambda_footswing": 0.3, "lambda_footpitch": 0.03, "a_footpitch": 0.02, "rho_footpitch": 0.0, "lambda_legspread": 0.04, "a_arms": 0.2, "k_r": 0.15, "k_p": 0.03, "phi_reset": -0.19999999999999984, "t_trans": 0.15}',6665534051892137817,0.09,0.3,4.0,1,0,'fell',0.075,NULL,'{"attempt": 2, "distance_m": 0.3, "fell": true, "fitness": 0.09, "reached": false, "reason": "fell", "source": "measurement", "speed_mps": 0.075, "time_s": 4.0, "top_speed_mps": null}',2.91992902755737304687e+00,'operator','2026-12-15T21:07:19Z');
CREATE UNIQUE INDEX trials_search ON trials (run, episode, trial_index) WHERE phase = 'search';
CREATE UNIQUE INDEX trials_reeval ON trials (run, individual, repetition) WHERE phase = 'reeval';
COMMIT;
