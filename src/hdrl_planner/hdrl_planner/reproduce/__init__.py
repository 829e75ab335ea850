"""Section 4 of the paper, regenerated: ``hdrl reproduce`` (issue 10).

Each experiment of section 4 (Figs. 6-12, Tables 5-6) is data, one YAML file under
``reproduce/experiments/`` (package data), loaded into typed dataclasses by :mod:`.spec`.  The
planner (:mod:`.plan`) expands an experiment and a reproduction preset (``quick`` or ``full``)
into trials with stable ids; a trial is one ``hdrl train`` run (``runs/reproduce/<trial_id>/``,
:class:`hdrl_planner.learning.train.Trainer`) followed by the evaluations the experiments that
use it ask for (:mod:`.trial`).  Trials whose training spec is the same are the same trial: the
seed-0 scenario-1 models of Fig. 6 are also those of Figs. 7, 8 and 9.

:mod:`.sweep` schedules the missing trials on Ray Tune (one CPU and one thread per trial, local by
default, or on the cluster of ``--address``); :mod:`.report` regenerates ``docs/REPRODUCTION.md``
and its figures from the small committed results under ``docs/results/reproduce/`` only;
:mod:`.compute` measures training rates and estimates the compute of each experiment.

Module layering: spec <- plan <- trial <- sweep; plan <- report, compute; cli imports them all
lazily.  Nothing here imports rclpy, and Ray is imported inside :mod:`.sweep` functions only.
"""
