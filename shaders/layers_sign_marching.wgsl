// Transparency pass (shared/layers.wgsl) with the sign marching root finder.

#import shared/layers.wgsl
#import shared/sign_marching.wgsl

