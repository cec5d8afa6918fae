-- Schema version 3: the largest damage on the target's floor and sides (`boundary_damage`).
ALTER TABLE runs ADD COLUMN boundary_damage REAL;
