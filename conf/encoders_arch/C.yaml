# Fig. 3.1C: cross-modality predictors M_i (eq. 3.19), then autoencode their predictions
name: C
