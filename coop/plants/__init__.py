"""Plant models and the thesis's examples."""
