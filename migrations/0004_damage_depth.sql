-- Schema version 4: the depth of the damage zone, D ≥ 0.5 (`damage_depth_mm`).
ALTER TABLE runs ADD COLUMN damage_depth_mm REAL;
