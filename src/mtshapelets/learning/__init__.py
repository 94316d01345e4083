"""The learner: everything ``fit`` runs, one stage a module (private).

:class:`~mtshapelets.ShapeletEventDetector` holds the hyperparameters and
hands the training data to :func:`mtshapelets.learning.pipeline.fit`, which
runs the stages top to bottom; read the modules in that order to read
``fit`` in order (``docs/architecture.md`` lists them a line each):

=====================  ==================================================
``pipeline``           ``fit`` itself: the stages below, in order
``tuning``             ``tune``: inner cross-validation around the whole
``checks``             the input: series, label sets, training data
``lengths``            candidate lengths, dimension subsets, ``sigma_min``
``timestamps``         time-stamp supervision (read here, used below)
``rules``              the method's rules; the per-class count caps
``search``             Alg. 1: every (dimension subset, length) step
``candidates``         Alg. 5-6: candidates and their pruning
``distances``          Alg. 2: BMD features over the probe cascade
``thresholds``         Alg. 3: a candidate's threshold and gain
``selection``          the best candidate per class; near-tie selections
``nearest``            the nearest-class selection among near-ties
``further``            further shapelets per class (``max_shapelets``)
``state``              what one search knows while it runs
``matching``           Alg. 7's matching of events (tuning, further shapelets)
=====================  ==================================================

Detection (:mod:`mtshapelets.detection`) and streaming
(:mod:`mtshapelets.streaming`) sit beside the learner and never import it;
the kernels (:mod:`mtshapelets._kernels`) sit below everything.
"""
