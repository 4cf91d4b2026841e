# The fragmenter (owns Voro++): filled by the fragmenter issue.
