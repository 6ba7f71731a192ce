# No update: the patient reads the therapist's back constraint as it is (Table 2's "before").
_target_: rehabgp.adaptation.none.NoAdaptation
