// Transparency pass (shared/layers.wgsl) with the hybrid root finder.

#import shared/layers.wgsl
#import shared/hybrid.wgsl

