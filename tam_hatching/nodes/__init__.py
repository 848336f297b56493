"""The EEVEE hatching node group: the group, the materials it goes into, its images and view curve."""
