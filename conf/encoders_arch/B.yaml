# Fig. 3.1B: encode the views y, decode the sources x (eq. 3.9)
name: B
