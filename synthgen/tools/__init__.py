"""Tools over finished datasets: inspection, previews, colour maps and exports."""
