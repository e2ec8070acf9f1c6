# The magnocellular pathway's patch autoencoders (Table B.1): (I_L,t-1, I_R,t-1, I_L,t, I_R,t) stacked on the
# channels, one autoencoder per scale (components/encoders/binocular.py).
name: patch
pathway: magno
hidden: 192     # filters of the 8x8 stride-4 layer
code: 48        # channels of the code s_i (1x1 layer); the decoder's 1x1 layer has 8*8*12 = 768 filters
patch_size: 8
stride: 4
resolution: 32  # px per side of each scale's image (section 5.3.3)
