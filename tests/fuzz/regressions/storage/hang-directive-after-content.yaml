%L:1.0
----ma.0
----matrix">
% 