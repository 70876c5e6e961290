%YAML:1.0
---
[ ]--#
-].
#-
# LM1: a- }r--
# Le--fc: }r--
# Lefc-
# LØ1: a- }r--
# Lefc--
# Lefca- }
i:r-òa- }
i:r--
# L [ ]ef
c