// Transparency pass (shared/layers.wgsl) with the knot insertion root finder.

#import shared/layers.wgsl
#import shared/knot_insertion.wgsl

