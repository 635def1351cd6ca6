# Example 2, FBIC with the same tuned contact impedance as the tuned FBAVIC (1, 40, 400), so the
# two differ only in the adaptation.
name: "Example 2: FBIC (tuned)"
extends: ../example2_fbic.yaml
generator:
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
