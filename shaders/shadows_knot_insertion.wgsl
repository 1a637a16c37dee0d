// Shadows pass (shared/shadows.wgsl) with the knot insertion root finder.

#import shared/shadows.wgsl
#import shared/knot_insertion.wgsl

