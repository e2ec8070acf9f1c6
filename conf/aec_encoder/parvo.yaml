# The parvocellular pathway's patch autoencoders (Table B.1): (I_L, I_R) stacked on the channels, one autoencoder per
# scale (components/encoders/binocular.py).
name: patch
pathway: parvo
hidden: 96      # filters of the 8x8 stride-4 layer
code: 24        # channels of the code s_i (1x1 layer); the decoder's 1x1 layer has 8*8*6 = 384 filters
patch_size: 8
stride: 4
resolution: 32  # px per side of each scale's image (section 5.3.3)
