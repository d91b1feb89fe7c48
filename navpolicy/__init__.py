"""The navigation policy as a library: what the policy service, the trainer service, the
`wary` commands and the benchmarks all import, so that no service owns the model.

    preprocess   scan -> network input (numpy only)
    network      NetConfig, PolicyNet, the deterministic pass, summarize (command and u)
    mc_dropout   dropout masks, the batched MC-dropout pass, dropout for training
    ensemble     a deep ensemble's pass, read with the same summarize
    modelfile    one file per model: weights and JSON card; the shipped default
    inference    Predictor: the one inference path (a model file in; commands, u, components,
                 conformal bands out, batched): what the policy service, calibrate, stress,
                 the bench and the study infer by
    conformal    split-conformal bands for v and w, normalised by the error estimate (numpy only)
    dataset      training arrays from recordings (numpy only)
    training     the seed's behaviour-cloning recipe, seeded and bit-deterministic

No Zenoh anywhere here. The package itself imports nothing, so `navpolicy.dataset` and
`navpolicy.preprocess` load without torch.
"""
