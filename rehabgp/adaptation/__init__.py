"""Therapist -> patient adaptation of the back constraint (paper, section 3.3).

Strategies (Hydra group ``adaptation``, ``conf/adaptation/<name>.yaml``):

* ``paper`` (:class:`PaperAdaptation`): gradient descent on ``W_P`` so the patient's sequence
  maps onto the ideal latent trajectory, regularised towards the therapist's weights;
* ``none`` (:class:`NoAdaptation`): the therapist's back constraint as is;
* ``parts`` (:class:`AffectedPartsAdaptation`): the paper's update in the affected body parts only.

>>> ideal = fit_ideal(model, therapist_demos, exercise="RTK")                 # doctest: +SKIP
>>> targets = align_ideal(ideal, patient_seqs)                                 # doctest: +SKIP
>>> adapted = PaperAdaptation().adapt(model, patient_seqs, targets)           # doctest: +SKIP
>>> adapted.map_to_robot(patient_seqs[0], role="patient")                      # doctest: +SKIP
"""
from rehabgp.adaptation.base import (AdaptationStrategy, PartProblem, build_strategy, gp_mean, therapist_state,
                                     torch_threads)
from rehabgp.adaptation.none import NoAdaptation
from rehabgp.adaptation.paper import PaperAdaptation
from rehabgp.adaptation.parts import AffectedPartsAdaptation
from rehabgp.adaptation.targets import align_ideal, fit_ideal

__all__ = ["AdaptationStrategy", "PartProblem", "PaperAdaptation", "NoAdaptation", "AffectedPartsAdaptation",
           "align_ideal", "build_strategy", "fit_ideal", "gp_mean", "therapist_state", "torch_threads"]
