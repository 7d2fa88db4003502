"""Simulated-regulator biped control (Sugihara, ICRA 2008) in Drake."""
