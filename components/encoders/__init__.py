"""Chapter 3's encoders: synthetic multimodal data (3.3.1), the architectures A, B and C (3.3.2-3.3.5) and
the readouts that measure what a code keeps (3.3.3). Importing the package registers its components."""

from components.encoders import architectures, realistic, synthetic, training  # noqa: F401
