// Transparency pass (shared/layers.wgsl) with the bezier subdivision root finder.

#import shared/layers.wgsl
#import shared/bezier_subdivision.wgsl

