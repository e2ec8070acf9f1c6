# Fig. 3.1A: jointly autoencode the views y (eq. 3.7)
name: A
